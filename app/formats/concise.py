"""concise: one line per diagnostic (``path:line:col: CODE [*] severity: message [rule]``), folded.

``[*]`` marks what ``--fix`` repairs; coloured on a terminal like text (app.formats.use_color)."""
from __future__ import annotations

from app.formats import fold, fold_note, headline, pairing_lines, skipped_lines, summary_line


def render(ctx) -> str:
    st = ctx.style
    out: list[str] = []
    for f in ctx.report.files:
        for d, others in fold(f.diagnostics, ctx.fold_threshold):
            line = headline(f.path, d, st, ctx.unsafe_fixes)
            if others:
                line += f" ({fold_note(d, others)})"
            out.append(line)
    out.extend(pairing_lines(ctx.report))
    out.extend(skipped_lines(ctx))
    out.append(summary_line(ctx.report, ctx.unsafe_fixes, st))
    return "\n".join(out) + "\n"
