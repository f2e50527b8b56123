"""sarif: SARIF 2.1.0 for GitHub code scanning (rules with descriptions/help/helpUri, regions)."""
from __future__ import annotations

import json
import os
from pathlib import Path
from urllib.parse import quote

SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
LEVEL = {"error": "error", "warning": "warning", "info": "note"}


def artifact_uri(path: str) -> dict:
    """Repository-relative URIs (relative to the current folder) where possible, else file URIs.
    The name's real bytes are percent-encoded, so a non-UTF-8 file name keeps its exact URI."""
    if path in ("-", ""):
        return {"uri": "stdin"}
    p = Path(path)
    if not p.is_absolute():
        return {"uri": quote(os.fsencode(p.as_posix())), "uriBaseId": "%SRCROOT%"}
    try:
        rel = p.relative_to(Path.cwd())
        return {"uri": quote(os.fsencode(rel.as_posix())), "uriBaseId": "%SRCROOT%"}
    except ValueError:
        return {"uri": p.as_uri()}


def rule_descriptor(r) -> dict:
    from app import docs
    return {
        "id": r.code,
        "name": r.name,
        "shortDescription": {"text": r.summary or r.name},
        "fullDescription": {"text": docs.plain_section(r, "What it does") or r.summary or r.name},
        "help": {"text": docs.rule_text(r), "markdown": docs.rule_markdown(r, heading_level=2)},
        "helpUri": docs.rule_url(r),
        "defaultConfiguration": {"level": LEVEL[r.severity]},
        "properties": {
            "tags": ["md5", *sorted(r.targets)],
            "precision": "very-high",
            "problem.severity": {"error": "error", "warning": "warning", "info": "recommendation"}[r.severity],
        },
    }


def build(report) -> dict:
    from app import __version__
    from rules import registry
    rules = list(registry.all_rules())
    index = {r.code: i for i, r in enumerate(rules)}
    results = []
    for f in report.files:
        loc_base = artifact_uri(f.path)
        for d in f.diagnostics:
            loc = {"physicalLocation": {
                "artifactLocation": dict(loc_base),
                "region": {"startLine": d.line, "startColumn": d.column,
                           "endLine": d.end_line, "endColumn": d.end_column}}}
            if d.path:
                loc["logicalLocations"] = [{"fullyQualifiedName": d.path, "kind": "member"}]
            res = {"ruleId": d.code, "level": LEVEL[d.severity], "message": {"text": d.message},
                   "locations": [loc], "properties": {"rule": d.rule}}
            if d.code in index:
                res["ruleIndex"] = index[d.code]
            results.append(res)
    run = {
        "tool": {"driver": {
            "name": "md5lint",
            "version": __version__,
            "semanticVersion": __version__.split("+")[0],
            "informationUri": _information_uri(),
            "rules": [rule_descriptor(r) for r in rules],
        }},
        "originalUriBaseIds": {"%SRCROOT%": {"uri": Path.cwd().as_uri() + "/"}},
        "columnKind": "unicodeCodePoints",
        "invocations": [{"executionSuccessful": True}],
        "results": results,
    }
    return {"$schema": SCHEMA, "version": "2.1.0", "runs": [run]}


def _information_uri() -> str:
    from app import docs
    return docs.project_url()


def render(ctx) -> str:
    from app.formats import clean_tree
    return json.dumps(clean_tree(build(ctx.report)), indent=2) + os.linesep
