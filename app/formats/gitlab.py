"""gitlab: GitLab Code Quality (Code Climate subset) JSON.

The fingerprint hashes (file, rule, structural path, occurrence), not the line, so a re-export
that moves lines keeps issues matched between the merge request and its target branch.
The rule's help line (and the fix ``--fix`` would apply) goes in Code Climate's ``content.body``
(Markdown), which GitLab shows with the issue.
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
            issue = {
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
            }
            body = _body(d)
            if body:
                issue["content"] = {"body": body}
            issues.append(issue)
    return json.dumps(clean_tree(issues), indent=2) + "\n"


def _body(d) -> str:
    parts = []
    if d.help:
        parts.append(f"**Help:** {d.help}")
    if d.fix is not None:
        how = "`md5lint check --fix`" if d.fix.applicability == "safe" else \
            "`md5lint check --fix --unsafe-fixes` (unsafe: changes what the engine does)"
        parts.append(f"**Fix:** {d.fix.title}, with {how}")
    if d.path:
        parts.append(f"At `{d.path}`")
    return "\n\n".join(parts)
