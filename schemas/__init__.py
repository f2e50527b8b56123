"""The MD5 formats: their block models, the report models, and the reader that builds them.

Nothing in this package imports from ``rules`` or ``app`` (dependencies run schemas <- rules <- app).
"""
from schemas.report import Diagnostic, FileReport, Report, Severity, Summary
from schemas.source import SourceMap, Span

__all__ = ["Diagnostic", "FileReport", "Report", "Severity", "SourceMap", "Span", "Summary"]
