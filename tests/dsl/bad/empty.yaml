# A scene with nothing in it.
