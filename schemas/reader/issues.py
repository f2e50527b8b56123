"""Names of the catalogue rules that the reader itself reports (each has a module in rules/syntax)."""

READER_RULES: tuple[str, ...] = (
    "unexpected-token",
    "unexpected-eof",
    "unterminated-string",
    "unterminated-comment",
    "invalid-number",
    "invalid-character",
    "unsupported-version",
    "missing-commandline",
    "nested-comment",
    "non-ascii-character",
    "leading-zero-number",
    "string-concatenation",
    "trailing-content",
)
