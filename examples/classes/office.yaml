# The class table of the office scenes, in a file of its own so that
# several scenes name it (`classes: ../classes/office.yaml`) and their
# masks agree on every id. These are the ids examples/office declares
# inline. See "classes" in sdgc-scene(5).
background: 0
table: 1
props: 2
unlabeled: 255
