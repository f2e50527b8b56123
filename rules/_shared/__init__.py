"""Analyses shared by several rules (cached on the LintContext with ctx.shared)."""
