"""The rule catalogue as JSON and as small self-contained HTML pages."""
from __future__ import annotations

import html
import re
from typing import Any

from app import docs
from rules import registry
from rules.base import Rule

SECTIONS = ("What it does", "Why it matters", "Example", "Use instead", "Options")


def docs_url(r: Rule) -> str:
    """This service's HTML page for the rule."""
    return f"/rules/{r.code}?format=html"


def rule_detail(r: Rule) -> dict[str, Any]:
    """Exactly ``md5lint rule CODE --format json`` plus ``docs_url`` (the page served here)."""
    return {**docs.rule_json(r), "docs_url": docs_url(r)}


def catalogue() -> list[dict[str, Any]]:
    """Exactly ``md5lint rules --format json``, each entry with ``docs_url``."""
    return [rule_detail(r) for r in registry.all_rules()]


# --- HTML -----------------------------------------------------------------------------------

_INLINE = re.compile(r"``(.+?)``|`([^`]+)`|\*\*(.+?)\*\*")


def _inline(text: str) -> str:
    out: list[str] = []
    pos = 0
    for m in _INLINE.finditer(text):
        out.append(html.escape(text[pos:m.start()]))
        code = m.group(1) if m.group(1) is not None else m.group(2)
        out.append(f"<code>{html.escape(code)}</code>" if code is not None
                   else f"<strong>{_inline(m.group(3))}</strong>")
        pos = m.end()
    out.append(html.escape(text[pos:]))
    return "".join(out)


def _table(rows: list[str]) -> str:
    cells = [[c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", row.strip().strip("|"))]
             for row in rows if not re.fullmatch(r"[\s|:-]+", row)]
    if not cells:
        return ""
    head, *body = cells
    return ("<table><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in head) + "</tr>"
            + "".join("<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in body)
            + "</table>")


def markdown_to_html(text: str) -> str:
    """Enough Markdown for rule docs: headings (ATX and underlined), fenced code, lists, pipe
    tables, paragraphs, inline code and bold. Everything is HTML-escaped."""
    out: list[str] = []
    para: list[str] = []
    items: list[str] = []
    rows: list[str] = []
    lines = text.splitlines()
    i = 0

    def flush() -> None:
        if rows:
            out.append(_table(rows))
            rows.clear()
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
            level = min(6, len(stripped) - len(stripped.lstrip("#")))
            out.append(f"<h{level}>{_inline(stripped.lstrip('#').strip())}</h{level}>")
        elif stripped.startswith("|"):
            if para or items:
                flush()
            rows.append(stripped)
        elif set(stripped) <= {"-", "="} and len(stripped) >= 3 and out and out[-1].startswith("<h2>") \
                and not para:
            pass    # the underline of a section title already turned into a heading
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
    body = (markdown_to_html(docs.rule_markdown(r, heading_level=1))
            + f'<p><a href="/rules/{html.escape(r.code)}">JSON</a> · <a href="/rules?format=html">All rules</a></p>')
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
