"""--statistics: counts per rule (text table or JSON list), most frequent first."""
from __future__ import annotations

import json


def counts(report):
    table: dict[str, dict] = {}
    for f in report.files:
        for d in f.diagnostics:
            row = table.setdefault(d.code, {"code": d.code, "rule": d.rule, "severity": d.severity,
                                            "count": 0, "files": set()})
            row["count"] += 1
            row["files"].add(f.path)
    rows = sorted(table.values(), key=lambda r: (-r["count"], r["code"]))
    for r in rows:
        r["files"] = len(r["files"])
    return rows


def render(ctx, as_json: bool = False) -> str:
    rows = counts(ctx.report)
    if as_json:
        return json.dumps(rows, indent=2) + "\n"
    if not rows:
        return "No findings.\n"
    w = max(len(r["rule"]) for r in rows)
    cw = max(len(f"{r['count']:,}") for r in rows)
    out = [f"{r['count']:>{cw},}  {r['code']}  {r['rule']:<{w}}  {r['severity']:<7}  "
           f"in {r['files']:,} file{'s' if r['files'] != 1 else ''}" for r in rows]
    return "\n".join(out) + "\n"
