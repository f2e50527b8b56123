"""MD0xx: what the reader reports (lexical and grammar defects), plus non-integer-value."""

MODULES = (
    "unexpected_token",
    "unexpected_eof",
    "unterminated_string",
    "unterminated_comment",
    "invalid_number",
    "non_integer_value",
    "invalid_character",
    "nested_comment",
    "non_ascii_character",
    "leading_zero_number",
    "string_concatenation",
    "trailing_content",
    "lfs_pointer",
    "integer_overflow",
)
