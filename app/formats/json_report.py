"""json: exactly ``schemas.report.Report`` (the contract other tools parse). Nothing folded."""
from __future__ import annotations

import json

from app.formats import clean_tree


def render(ctx) -> str:
    return json.dumps(clean_tree(ctx.report.model_dump(mode="json")), indent=2) + "\n"
