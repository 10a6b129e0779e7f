"""Package data: the committed template libraries (esec-library/1), built by
``esec study --build-library``."""
