"""concise: one line per diagnostic (``path:line:col: CODE severity: message [rule]``), folded."""
from __future__ import annotations

from app.formats import fold, fold_note, headline, pairing_lines, skipped_lines, summary_line


def render(ctx) -> str:
    out: list[str] = []
    for f in ctx.report.files:
        for d, others in fold(f.diagnostics, ctx.fold_threshold):
            line = headline(f.path, d)
            if others:
                line += f" ({fold_note(d, others)})"
            out.append(line)
    out.extend(pairing_lines(ctx.report))
    out.extend(skipped_lines(ctx))
    out.append(summary_line(ctx.report))
    return "\n".join(out) + "\n"
