import sys; sys.exit(77)
