"""The reader and lexer (schemas/), MD5Version 6 files, and the test file generator (tests/generate.py)."""
