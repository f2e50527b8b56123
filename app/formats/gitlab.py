"""gitlab: GitLab Code Quality (Code Climate subset) JSON.

The fingerprint hashes (file, rule, structural path, occurrence), not the line, so a re-export
that moves lines keeps issues matched between the merge request and its target branch.
"""
from __future__ import annotations

import hashlib
import json

from app.formats import clean_tree

SEVERITY = {"error": "major", "warning": "minor", "info": "info"}


def render(ctx) -> str:
    issues = []
    for f in ctx.report.files:
        seen: dict[tuple, int] = {}
        for d in f.diagnostics:
            key = (f.path, d.rule, d.path)
            n = seen.get(key, 0)
            seen[key] = n + 1
            key_bytes = "\x00".join((f.path, d.rule, d.path, str(n))).encode("utf-8", "surrogateescape")
            fp = hashlib.sha256(key_bytes).hexdigest()
            issues.append({
                "type": "issue",
                "check_name": f"{d.code} {d.rule}",
                "description": f"{d.code} {d.message}",
                "categories": ["Bug Risk" if d.severity == "error" else "Style" if d.severity == "info"
                               else "Compatibility"],
                "severity": SEVERITY[d.severity],
                "fingerprint": fp,
                "location": {"path": f.path,
                             "positions": {"begin": {"line": d.line, "column": d.column},
                                           "end": {"line": d.end_line, "column": d.end_column}}},
            })
    return json.dumps(clean_tree(issues), indent=2) + "\n"
