# The design page and the code agree: every citation of docs/design.md
# names a decision or section it has, every file a comment names exists,
# and the code's comments carry no issue numbers or commit hashes
# (scripts/check-docs says what it reads and why).
test('docs_citations', find_program('../../scripts/check-docs'),
  workdir: meson.project_source_root())

# The dataset's reference page is clean under mandoc's linter (warnings
# fail); dataset_reference (tests/e2e) checks what it says.
mandoc_docs = find_program('mandoc', required: false)
if mandoc_docs.found()
  test('man_sdgc-dataset.5', mandoc_docs,
    args: ['-Tlint', '-W', 'warning', meson.project_source_root() / 'man' / 'sdgc-dataset.5'])
endif
