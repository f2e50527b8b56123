"""json-lines: one JSON object per diagnostic, the Diagnostic fields plus ``file`` and ``kind``."""
from __future__ import annotations

import json

from app.formats import clean_tree


def render(ctx) -> str:
    out = []
    for f in ctx.report.files:
        for d in f.diagnostics:
            out.append(json.dumps(clean_tree({"file": f.path, "kind": f.kind, **d.model_dump(mode="json")})))
    return "".join(line + "\n" for line in out)
