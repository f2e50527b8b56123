"""text (default): each diagnostic's line, the source line with a caret under the span, then its
notes (ruff-like)::

    box.md5mesh:19:19: MD405 [*] warning: Vert 2 of mesh 0: ... [weight-sum-not-one]
     19 | 	vert 2 ( 1 1 ) 1 2
        | 	                 ^
      = at meshes[0].verts[2]
      = help: Renormalise the vert's weights so their biases sum to 1
      = fix: Renormalise the biases of vert 2 to sum to 1 (unsafe: --unsafe-fixes)

``[*]`` marks what ``--fix`` repairs; the summary line counts them. Coloured on a terminal
(app.formats.use_color): severity, bold code, the caret in the severity's colour, the notes' labels.
"""
from __future__ import annotations

from app.formats import Style, fold, fold_note, headline, pairing_lines, skipped_lines, summary_line

MAX_SHOWN = 160   # characters of a source line shown around the column


def excerpt(raw: bytes, d, style: Style | None = None) -> list[str]:
    st = style or Style(False)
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
    return [f"{st.gutter(f' {num} |')} {lead}{text}",
            f"{st.gutter(f' {pad} |')} {' ' * len(lead)}{prefix}{st.severity(d.severity, '^' * width)}"]


def notes(d, others, style: Style | None = None) -> list[str]:
    """The ``  = ...`` lines under a diagnostic: where, help, fix, and the fold note."""
    st = style or Style(False)
    out = []
    if d.path:
        out.append(f"  {st.label('= at')} {d.path}")
    if getattr(d, "help", None):
        out.append(f"  {st.label('= help:')} {d.help}")
    fix = getattr(d, "fix", None)
    if fix is not None:
        how = "" if fix.applicability == "safe" else " (unsafe: --unsafe-fixes)"
        out.append(f"  {st.label('= fix:')} {fix.title}{how}")
    if others:
        out.append(f"  {st.label('=')} {fold_note(d, others)}")
    return out


def render(ctx) -> str:
    st = ctx.style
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
            out.append(headline(f.path, d, st, ctx.unsafe_fixes))
            raw = lines.line_bytes(d.line) if lines is not None else None
            if raw is not None:
                out.extend(excerpt(raw, d, st))
            out.extend(notes(d, others, st))
            out.append("")
        if f.truncated:
            n = sum(f.omitted.values())
            out.append(f"{f.path}: {n:,} more diagnostics not listed (capped)")
            out.append("")
    out.extend(pairing_lines(ctx.report))
    out.extend(skipped_lines(ctx))
    out.append(summary_line(ctx.report, ctx.unsafe_fixes, st))
    return "\n".join(out) + "\n"
