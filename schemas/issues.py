"""The catalogue rules the reader (schemas/lexer.py, schemas/reader/) itself reports, named once (each has a module in rules/syntax or
rules/structure that forwards the reader's issues; tests/ check every name is a catalogue rule)."""


class R:
    UNEXPECTED_TOKEN = "unexpected-token"
    UNEXPECTED_EOF = "unexpected-eof"
    UNTERMINATED_STRING = "unterminated-string"
    UNTERMINATED_COMMENT = "unterminated-comment"
    INVALID_NUMBER = "invalid-number"
    INVALID_CHARACTER = "invalid-character"
    UNSUPPORTED_VERSION = "unsupported-version"
    MISSING_COMMANDLINE = "missing-commandline"
    NESTED_COMMENT = "nested-comment"
    NON_ASCII_CHARACTER = "non-ascii-character"
    LEADING_ZERO_NUMBER = "leading-zero-number"
    STRING_CONCATENATION = "string-concatenation"
    TRAILING_CONTENT = "trailing-content"
    LFS_POINTER = "lfs-pointer"
    INTEGER_OVERFLOW = "integer-overflow"


READER_RULES: tuple[str, ...] = tuple(v for k, v in vars(R).items() if k.isupper())
