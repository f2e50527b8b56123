"""github: GitHub Actions workflow-command annotations.

GitHub shows at most 10 error, 10 warning and 10 notice annotations per step, so errors come
first, each level is capped at 10, and one summary notice (which takes a notice slot) says how
many were left out. Every finding is also printed as a plain concise line, so the log is complete.
Escaping follows actions/toolkit: ``%``, CR and LF in the message; also ``:`` and ``,`` in
properties.
"""
from __future__ import annotations

from app.formats import headline, skipped_lines, summary_line

LIMIT = 10
COMMAND = {"error": "error", "warning": "warning", "info": "notice"}


def escape_data(s: str) -> str:
    return s.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(s: str) -> str:
    return escape_data(s).replace(":", "%3A").replace(",", "%2C")


def annotation(path: str, d) -> str:
    props = [("file", path), ("line", d.line), ("col", d.column), ("endLine", d.end_line),
             ("endColumn", d.end_column), ("title", f"{d.code} {d.rule}")]
    prop = ",".join(f"{k}={escape_property(str(v))}" for k, v in props)
    return f"::{COMMAND[d.severity]} {prop}::{escape_data(d.message)}"


def render(ctx) -> str:
    by_level: dict[str, list] = {"error": [], "warning": [], "info": []}
    for f in ctx.report.files:
        for d in f.diagnostics:
            by_level[d.severity].append((f.path, d))
    total = sum(len(v) for v in by_level.values())
    shown: dict[str, list] = {}
    left_out = 0
    for level in ("error", "warning", "info"):
        shown[level] = by_level[level][:LIMIT]
        left_out += len(by_level[level]) - len(shown[level])
    if left_out and len(shown["info"]) == LIMIT:    # keep a notice slot for the summary
        shown["info"].pop()
        left_out += 1
    out = [annotation(p, d) for level in ("error", "warning", "info") for p, d in shown[level]]
    if left_out:
        msg = (f"md5lint: {left_out:,} of {total:,} findings are not annotated (GitHub shows at most "
               f"{LIMIT} per severity per step); see the step log or the SARIF report for all")
        out.append(f"::notice title={escape_property('md5lint')}::{escape_data(msg)}")
    for f in ctx.report.files:
        for d in f.diagnostics:
            out.append(headline(f.path, d))
    out.extend(skipped_lines(ctx))
    out.append(summary_line(ctx.report))
    return "\n".join(out) + "\n"
