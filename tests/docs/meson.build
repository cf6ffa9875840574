# The design page and the code agree: every citation of docs/design.md
# names a decision or section it has, every file a comment names exists,
# and the code's comments carry no issue numbers or commit hashes
# (scripts/check-docs says what it reads and why).
test('docs_citations', find_program('../../scripts/check-docs'),
  workdir: meson.project_source_root())
