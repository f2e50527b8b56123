"""MD9xx: linter meta rules. Their findings are made outside the checks: unused suppressions by
app.suppressions, internal errors by rules.engine."""

MODULES = ("unused_suppression", "internal_error")
