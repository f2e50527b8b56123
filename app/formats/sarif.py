"""sarif: SARIF 2.1.0 for GitHub code scanning.

Each rule carries its documentation, so code scanning shows it without following any link:
``fullDescription`` (What it does) and ``help`` (the whole doc, with the cited engine sections by
title) as both ``text`` and ``markdown``. ``helpUri`` and the driver's ``informationUri`` are set only
when the docs are published (``MD5LINT_DOCS_URL``, app.docs.docs_base); the markdown's citations
are then links too, else plain text. Each result carries the diagnostic's help line and fix in
``properties`` (SARIF ``fixes`` need the edits themselves, which reports do not hold).
"""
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


def rule_descriptor(r, base: str | None = None) -> dict:
    from app import docs
    links = docs.absolute_links(base) if base else docs.PLAIN
    what = docs.plain_section(r, "What it does") or r.summary or r.name
    desc = {
        "id": r.code,
        "name": r.name,
        "shortDescription": {"text": r.summary or r.name},
        "fullDescription": {"text": what, "markdown": docs.link_citations(what, links)},
        "help": {"text": docs.rule_text(r),
                 "markdown": docs.rule_markdown(r, heading_level=2, links=links, references=True)},
        "defaultConfiguration": {"level": LEVEL[r.severity]},
        "properties": {
            "tags": ["md5", *sorted(r.targets)],
            "precision": "very-high",
            "problem.severity": {"error": "error", "warning": "warning", "info": "recommendation"}[r.severity],
        },
    }
    if base:
        desc["helpUri"] = docs.rule_url(r)
    return desc


def build(report) -> dict:
    from app import __version__, docs
    from rules import registry
    base = docs.docs_base()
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
            props = {"rule": d.rule}
            if d.help:
                props["help"] = d.help
            if d.fix is not None:
                props["fix"] = {"applicability": d.fix.applicability, "title": d.fix.title}
            res = {"ruleId": d.code, "level": LEVEL[d.severity], "message": {"text": d.message},
                   "locations": [loc], "properties": props}
            if d.code in index:
                res["ruleIndex"] = index[d.code]
            results.append(res)
    driver = {
        "name": "md5lint",
        "version": __version__,
        "semanticVersion": __version__.split("+")[0],
        "rules": [rule_descriptor(r, base) for r in rules],
    }
    if base:
        driver["informationUri"] = f"{base}/README.md"
    run = {
        "tool": {"driver": driver},
        "originalUriBaseIds": {"%SRCROOT%": {"uri": Path.cwd().as_uri() + "/"}},
        "columnKind": "unicodeCodePoints",
        "invocations": [{"executionSuccessful": True}],
        "results": results,
    }
    return {"$schema": SCHEMA, "version": "2.1.0", "runs": [run]}


def render(ctx) -> str:
    from app.formats import clean_tree
    return json.dumps(clean_tree(build(ctx.report)), indent=2) + os.linesep
