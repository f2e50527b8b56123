"""The rule catalogue as JSON and as small self-contained HTML pages."""
from __future__ import annotations

import html
import re
from typing import Any

from rules import registry
from rules.base import Rule

SECTIONS = ("What it does", "Why it matters", "Example", "Use instead", "Options")


def docs_url(r: Rule) -> str:
    return f"/rules/{r.code}?format=html"


def options_info(r: Rule) -> list[dict[str, Any]]:
    out = []
    for name, field in r.options.model_fields.items():
        default = field.get_default(call_default_factory=True)
        if isinstance(default, (tuple, set, frozenset)):
            default = list(default)
        ann = field.annotation
        out.append({"name": name, "type": getattr(ann, "__name__", str(ann)).replace("typing.", ""),
                    "default": default, "description": field.description or ""})
    return out


def rule_summary(r: Rule) -> dict[str, Any]:
    return {"code": r.code, "name": r.name, "severity": r.severity, "targets": list(r.targets),
            "summary": r.summary, "url": f"/rules/{r.code}", "docs_url": docs_url(r)}


def rule_detail(r: Rule) -> dict[str, Any]:
    d = rule_summary(r)
    d["kind_severity"] = dict(r.kind_severity)
    d["explanation"] = r.doc
    d["options"] = options_info(r)
    return d


def catalogue() -> list[dict[str, Any]]:
    return [rule_summary(r) for r in registry.all_rules()]


# --- HTML -----------------------------------------------------------------------------------

_INLINE_CODE = re.compile(r"`([^`]+)`")


def _inline(text: str) -> str:
    parts = _INLINE_CODE.split(text)
    return "".join(f"<code>{html.escape(p)}</code>" if i % 2 else html.escape(p)
                   for i, p in enumerate(parts))


def markdown_to_html(text: str) -> str:
    """Enough Markdown for rule docs: headings, fenced code, lists, paragraphs, inline code."""
    out: list[str] = []
    para: list[str] = []
    items: list[str] = []
    lines = text.splitlines()
    i = 0

    def flush() -> None:
        if para:
            out.append(f"<p>{_inline(' '.join(s.strip() for s in para))}</p>")
            para.clear()
        if items:
            out.append("<ul>" + "".join(f"<li>{_inline(it)}</li>" for it in items) + "</ul>")
            items.clear()

    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if stripped.startswith("```"):
            flush()
            lang = stripped[3:].strip()
            body: list[str] = []
            i += 1
            while i < len(lines) and not lines[i].strip().startswith("```"):
                body.append(lines[i])
                i += 1
            cls = f' class="lang-{html.escape(lang)}"' if lang else ""
            out.append(f"<pre><code{cls}>{html.escape(chr(10).join(body))}</code></pre>")
        elif stripped.startswith("#"):
            flush()
            level = min(6, len(stripped) - len(stripped.lstrip("#")) + 1)
            out.append(f"<h{level}>{_inline(stripped.lstrip('#').strip())}</h{level}>")
        elif stripped.rstrip(":") in SECTIONS and not para:
            flush()
            out.append(f"<h2>{html.escape(stripped.rstrip(':'))}</h2>")
        elif set(stripped) <= {"-", "="} and len(stripped) >= 3 and para:
            title = " ".join(para)
            para.clear()
            flush()
            out.append(f"<h2>{_inline(title)}</h2>")
        elif stripped.startswith(("- ", "* ")):
            if para:
                flush()
            items.append(stripped[2:])
        elif not stripped:
            flush()
        elif items and line.startswith((" ", "\t")):
            items[-1] += " " + stripped
        else:
            if items:
                flush()
            para.append(stripped)
        i += 1
    flush()
    return "\n".join(out)


def _page(title: str, body: str) -> str:
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title>
<link rel="stylesheet" href="/static/app.css">
</head><body class="docs">
<header class="top"><a class="brand" href="/">md5lint</a>
<nav><a href="/">Validate files</a> <a href="/rules?format=html">Rules</a> <a href="/docs">API</a></nav></header>
<main>{body}</main></body></html>
"""


def rule_html(r: Rule) -> str:
    sev = html.escape(r.severity)
    meta = (f'<p class="meta"><span class="sev sev-{sev}">{sev}</span> '
            f'applies to {html.escape(", ".join(r.targets))}</p>')
    opts = ""
    if options_info(r):
        rows = "".join(
            f"<tr><td><code>{html.escape(o['name'])}</code></td><td>{html.escape(str(o['type']))}</td>"
            f"<td><code>{html.escape(repr(o['default']))}</code></td><td>{_inline(o['description'])}</td></tr>"
            for o in options_info(r))
        opts = ("<h2>Option reference</h2><table class=\"opts\"><tr><th>Option</th><th>Type</th>"
                f"<th>Default</th><th>Description</th></tr>{rows}</table>")
    body = (f"<h1><code>{html.escape(r.code)}</code> {html.escape(r.name)}</h1>{meta}"
            f"<p class=\"summary\">{_inline(r.summary)}</p>{markdown_to_html(r.doc)}{opts}"
            f'<p><a href="/rules/{html.escape(r.code)}">JSON</a> · <a href="/rules?format=html">All rules</a></p>')
    return _page(f"{r.code} {r.name} — md5lint", body)


def catalogue_html() -> str:
    rows = "".join(
        f'<tr><td><a href="{docs_url(r)}"><code>{html.escape(r.code)}</code></a></td>'
        f"<td>{html.escape(r.name)}</td><td><span class=\"sev sev-{html.escape(r.severity)}\">"
        f"{html.escape(r.severity)}</span></td><td>{_inline(r.summary)}</td></tr>"
        for r in registry.all_rules())
    if not rows:
        rows = '<tr><td colspan="4">No rules are registered.</td></tr>'
    body = ("<h1>Rules</h1><table class=\"rules\"><tr><th>Code</th><th>Name</th><th>Severity</th>"
            f"<th>Summary</th></tr>{rows}</table>")
    return _page("Rules — md5lint", body)
