"""MD9xx: linter meta rules (suppression hygiene). Their findings are computed by app.suppressions."""

MODULES = ("unused_suppression",)
