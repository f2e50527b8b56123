"""MD9xx: linter meta rules. Their findings are made outside the checks: unused suppressions by
app.suppressions, internal errors by rules.engine, unreadable files by the command line's input
collection (app.inputs)."""

MODULES = ("unused_suppression", "internal_error", "unreadable_file")
