"""text (default): each diagnostic's line, then the source line with a caret under the span."""
from __future__ import annotations

from app.formats import fold, fold_note, headline, pairing_lines, skipped_lines, summary_line

MAX_SHOWN = 160   # characters of a source line shown around the column


def excerpt(raw: bytes, d) -> list[str]:
    col = max(1, d.column)
    width = (d.end_column - d.column) if d.end_line == d.line else len(raw) - col + 1
    width = max(1, min(width, MAX_SHOWN))
    start = 0
    if col > MAX_SHOWN:
        start = col - 40
    shown = raw[start:start + MAX_SHOWN + 40]
    prefix = "".join("\t" if b == 9 else " " for b in raw[start:col - 1])
    text = shown.decode("utf-8", "replace").replace("\x00", "\\0")
    lead = "..." if start else ""
    num = str(d.line)
    pad = " " * len(num)
    return [f" {num} | {lead}{text}", f" {pad} | {' ' * len(lead)}{prefix}{'^' * width}"]


def render(ctx) -> str:
    out: list[str] = []
    for f in ctx.report.files:
        if not f.diagnostics:
            continue
        lines = None
        data = ctx.source(f.path)
        if data is not None:
            from schemas.source import SourceMap
            lines = SourceMap(data)
        for d, others in fold(f.diagnostics, ctx.fold_threshold):
            out.append(headline(f.path, d))
            raw = lines.line_bytes(d.line) if lines is not None else None
            if raw is not None:
                out.extend(excerpt(raw, d))
            if d.path:
                out.append(f"  = at {d.path}")
            if others:
                out.append(f"  = {fold_note(d, others)}")
            out.append("")
        if f.truncated:
            n = sum(f.omitted.values())
            out.append(f"{f.path}: {n:,} more diagnostics not listed (capped)")
            out.append("")
    out.extend(pairing_lines(ctx.report))
    out.extend(skipped_lines(ctx))
    out.append(summary_line(ctx.report))
    return "\n".join(out) + "\n"
