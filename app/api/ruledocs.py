"""The rule catalogue as JSON and as small self-contained HTML pages, and the engine facts page.

Rule pages (``/rules/{code}?format=html``) link every docs/engine.md citation of a rule
("docs/engine.md §2.3", "checklist M21") to ``/docs/engine#<anchor>``: this service's rendering of
docs/engine.md (``router``; the copy installed with the package, app/data/engine.md), whose headings
carry GitHub's anchors (app.docs.github_anchor), so the same fragment works here and on GitHub.
Users of the service need no repository.
"""
from __future__ import annotations

import html
import re
from functools import lru_cache
from typing import Any, Callable

from fastapi import APIRouter, Depends
from fastapi.responses import HTMLResponse

from app import docs
from app.api.deps import require_token
from rules import registry
from rules.base import Rule

SECTIONS = ("What it does", "Why it matters", "Example", "Use instead", "Fix", "Options")
ENGINE_PATH = "/docs/engine"

# the service's own pages for what RULES.md and docs/engine.md link to
SERVICE_LINKS = docs.Links(engine=lambda a: f"{ENGINE_PATH}#{a}" if a else ENGINE_PATH,
                           rule=lambda r: docs_url(r))
_IN_PAGE = docs.Links(engine=lambda a: f"#{a}" if a else "#", rule=lambda r: docs_url(r))


def docs_url(r: Rule) -> str:
    """This service's HTML page for the rule."""
    return f"/rules/{r.code}?format=html"


def rule_detail(r: Rule) -> dict[str, Any]:
    """Exactly ``md5lint rule CODE --format json`` plus ``docs_url`` (the page served here)."""
    return {**docs.rule_json(r), "docs_url": docs_url(r)}


def catalogue() -> list[dict[str, Any]]:
    """Exactly ``md5lint rules --format json``, each entry with ``docs_url``."""
    return [rule_detail(r) for r in registry.all_rules()]


# --- Markdown -> HTML -----------------------------------------------------------------------

_INLINE = re.compile(r"(?P<tick>`+)(?P<code>.+?)(?P=tick)(?!`)"
                     r"|\[(?P<text>(?:`[^`]*`|[^\]])*)\]\((?P<url>[^)\s]*)\)"
                     r"|\*\*(?P<strong>.+?)\*\*"
                     r"|(?<![\w*])\*(?P<em>[^*\s](?:[^*]*[^*\s])?)\*(?![\w*])", re.S)
_SCHEME = re.compile(r"^[a-z][a-z0-9+.-]*:", re.I)

LinkHook = Callable[[str], "str | None"]


def _keep(url: str) -> str | None:
    """The default link policy: http(s) URLs, paths and fragments; no other scheme (javascript:)."""
    if _SCHEME.match(url):
        return url if url.lower().startswith(("http://", "https://")) else None
    return url


def _inline(text: str, link: LinkHook = _keep) -> str:
    out: list[str] = []
    pos = 0
    for m in _INLINE.finditer(text):
        out.append(html.escape(text[pos:m.start()]))
        if m.group("tick") is not None:
            code = m.group("code")
            if code.strip() and code[0] == " " and code[-1] == " ":
                code = code[1:-1]
            out.append(f"<code>{html.escape(code)}</code>")
        elif m.group("url") is not None:
            inner = _inline(m.group("text"), link)
            target = link(m.group("url"))
            out.append(f'<a href="{html.escape(target, quote=True)}">{inner}</a>' if target else inner)
        elif m.group("strong") is not None:
            out.append(f"<strong>{_inline(m.group('strong'), link)}</strong>")
        else:
            out.append(f"<em>{_inline(m.group('em'), link)}</em>")
        pos = m.end()
    out.append(html.escape(text[pos:]))
    return "".join(out)


def _cells(row: str) -> list[str]:
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", row.strip().strip("|"))]


def _table(rows: list[str], link: LinkHook) -> str:
    cells = [_cells(row) for row in rows if not re.fullmatch(r"[\s|:-]+", row)]
    if not cells:
        return ""
    head, *body = cells
    return ("<table><tr>" + "".join(f"<th>{_inline(c, link)}</th>" for c in head) + "</tr>"
            + "".join("<tr>" + "".join(f"<td>{_inline(c, link)}</td>" for c in r) + "</tr>" for r in body)
            + "</table>")


_FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})\s*([\w+-]*)")
_ATX = re.compile(r"^ {0,3}(#{1,6})(?:[ \t]+(.*?))?(?:[ \t]+#+)?[ \t]*$")
_HR = re.compile(r"^ {0,3}([-*_])(?:[ \t]*\1){2,}[ \t]*$")
_ITEM = re.compile(r"^( *)([*+-]|\d{1,9}[.)])( +|$)")
_UNDERLINE = re.compile(r"^ {0,3}(=+|-{3,})[ \t]*$")


class _Anchors:
    """GitHub's anchors for the headings, in document order (repeats numbered)."""

    def __init__(self, on: bool):
        self.on = on
        self.seen: dict[str, int] = {}

    def attr(self, title: str) -> str:
        if not self.on:
            return ""
        base = docs.github_anchor(title)
        a = base
        if base in self.seen:
            self.seen[base] += 1
            a = f"{base}-{self.seen[base]}"
        else:
            self.seen[base] = 0
        return f' id="{html.escape(a, quote=True)}"'


def _starts_block(line: str) -> bool:
    s = line.strip()
    return bool(not s or _FENCE.match(line) or _ATX.match(line) or _HR.match(line) or _ITEM.match(line)
                or s.startswith(("|", ">")))


def _blocks(lines: list[str], link: LinkHook, anchors: _Anchors) -> list[str]:
    out: list[str] = []
    i = 0
    n = len(lines)
    while i < n:
        line = lines[i]
        s = line.strip()
        if not s:
            i += 1
            continue
        f = _FENCE.match(line)
        if f:
            indent, fence, lang = len(f.group(1)), f.group(2), f.group(3)
            body: list[str] = []
            i += 1
            while i < n and not (lines[i].strip().startswith(fence[0] * len(fence))
                                 and set(lines[i].strip()) <= {fence[0]}):
                body.append(lines[i][indent:] if lines[i][:indent].strip() == "" else lines[i])
                i += 1
            i += 1
            cls = f' class="lang-{html.escape(lang)}"' if lang else ""
            out.append(f"<pre><code{cls}>{html.escape(chr(10).join(body))}</code></pre>")
            continue
        m = _ATX.match(line)
        if m:
            level, title = len(m.group(1)), (m.group(2) or "")
            out.append(f"<h{level}{anchors.attr(title)}>{_inline(title, link)}</h{level}>")
            i += 1
            continue
        if _HR.match(line):
            out.append("<hr>")
            i += 1
            continue
        if s.startswith("|"):
            rows = []
            while i < n and lines[i].strip().startswith("|"):
                rows.append(lines[i].strip())
                i += 1
            out.append(_table(rows, link))
            continue
        if s.startswith(">"):
            quoted = []
            while i < n and lines[i].strip().startswith(">"):
                q = lines[i].strip()[1:]
                quoted.append(q[1:] if q.startswith(" ") else q)
                i += 1
            out.append("<blockquote>" + "\n".join(_blocks(quoted, link, anchors)) + "</blockquote>")
            continue
        it = _ITEM.match(line)
        if it:
            i, html_list = _list(lines, i, link, anchors)
            out.append(html_list)
            continue
        if s.rstrip(":") in SECTIONS and (i + 1 >= n or not lines[i + 1].strip()
                                          or _UNDERLINE.match(lines[i + 1])):
            # a rule docstring's section title (underlined, or alone on its line)
            out.append(f"<h2>{html.escape(s.rstrip(':'))}</h2>")
            i += 2 if i + 1 < n and _UNDERLINE.match(lines[i + 1]) else 1
            continue
        para = [s]
        i += 1
        while i < n and lines[i].strip() and not _starts_block(lines[i]) \
                and not _UNDERLINE.match(lines[i]):
            para.append(lines[i].strip())
            i += 1
        if i < n and _UNDERLINE.match(lines[i]):            # a setext heading
            level = 1 if lines[i].strip()[0] == "=" else 2
            title = " ".join(para)
            out.append(f"<h{level}{anchors.attr(title)}>{_inline(title, link)}</h{level}>")
            i += 1
            continue
        out.append(f"<p>{_inline(' '.join(para), link)}</p>")
    return out


def _list(lines: list[str], i: int, link: LinkHook, anchors: _Anchors) -> tuple[int, str]:
    first = _ITEM.match(lines[i])
    base_indent = len(first.group(1))
    ordered = first.group(2)[0].isdigit()
    items: list[list[str]] = []
    n = len(lines)
    while i < n:
        m = _ITEM.match(lines[i])
        if not m or len(m.group(1)) != base_indent or m.group(2)[0].isdigit() != ordered:
            break
        content_indent = len(m.group(0)) if m.group(3) else len(m.group(0)) + 1
        item = [lines[i][len(m.group(0)):]]
        i += 1
        while i < n:
            nxt = lines[i]
            if not nxt.strip():
                # a blank line: the item goes on only if the next text is indented into it
                j = i + 1
                while j < n and not lines[j].strip():
                    j += 1
                if j < n and len(lines[j]) - len(lines[j].lstrip()) >= content_indent:
                    item.extend([""] * (j - i))
                    i = j
                    continue
                break
            ind = len(nxt) - len(nxt.lstrip())
            if ind >= content_indent or (ind > base_indent and _ITEM.match(nxt)):
                item.append(nxt[min(ind, content_indent):])
            elif _starts_block(nxt):
                break
            else:
                item.append(nxt.strip())                 # a lazy continuation line
            i += 1
        items.append(item)
    tag = "ol" if ordered else "ul"
    start = ""
    if ordered:
        num = int(first.group(2)[:-1])
        start = f' start="{num}"' if num != 1 else ""
    rendered = []
    for item in items:
        inner = "\n".join(_blocks(item, link, anchors))
        if inner.startswith("<p>") and inner.count("<p>") == 1:   # a tight item: no paragraph
            inner = inner[3:].replace("</p>", "", 1)
        rendered.append(f"<li>{inner}</li>")
    return i, f"<{tag}{start}>" + "".join(rendered) + f"</{tag}>"


def markdown_to_html(text: str, *, link: LinkHook = _keep, anchors: bool = False) -> str:
    """Enough Markdown for the rule docs and docs/engine.md: ATX and underlined headings (with
    GitHub's anchors as ids when ``anchors``), fenced code, nested bullet and numbered lists, pipe
    tables, block quotes, rules, paragraphs; inline code, links (``link`` maps or drops each URL),
    bold and italics. Everything is HTML-escaped."""
    return "\n".join(_blocks(text.splitlines(), link, _Anchors(anchors)))


def _page(title: str, body: str) -> str:
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title>
<link rel="stylesheet" href="/static/app.css">
</head><body class="docs">
<header class="top"><a class="brand" href="/">md5lint</a>
<nav><a href="/">Validate files</a> <a href="/rules?format=html">Rules</a> <a href="{ENGINE_PATH}">Engine facts</a> <a href="/docs">API</a></nav></header>
<main>{body}</main></body></html>
"""


def rule_html(r: Rule) -> str:
    body = (markdown_to_html(docs.rule_markdown(r, heading_level=1, links=SERVICE_LINKS))
            + f'<p><a href="/rules/{html.escape(r.code)}">JSON</a> · <a href="/rules?format=html">All rules</a>'
            f' · <a href="{ENGINE_PATH}">Engine facts</a></p>')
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
            f"<th>Summary</th></tr>{rows}</table>"
            f'<p>Every rule relies on the <a href="{ENGINE_PATH}">engine facts</a>.</p>')
    return _page("Rules — md5lint", body)


# --- docs/engine.md ---------------------------------------------------------------------------

_RULE_ANCHOR = re.compile(r"^(?:\.\./)?RULES\.md(?:#(?P<anchor>[\w-]*))?$")


def _engine_link(url: str) -> str | None:
    """docs/engine.md's links on this service: its own fragments stay, RULES.md becomes the rule
    pages, other repository files (which the service does not have) become plain text."""
    if url.startswith("#") or url.lower().startswith(("http://", "https://")):
        return url
    m = _RULE_ANCHOR.match(url)
    if m:
        code = (m.group("anchor") or "").split("-", 1)[0].upper()
        r = registry.get(code) if code else None
        return docs_url(r) if r is not None else "/rules?format=html"
    return None


@lru_cache(maxsize=1)
def engine_html() -> str:
    """docs/engine.md as an HTML page: GitHub's anchors on its headings, its § references linked
    to them."""
    text = docs.engine_text()
    if not text:
        body = "<h1>Engine facts</h1><p>docs/engine.md is not installed with this service.</p>"
    else:
        body = markdown_to_html(docs.link_citations(text, _IN_PAGE), link=_engine_link, anchors=True)
    return _page("Engine facts — md5lint", body)


router = APIRouter(dependencies=[Depends(require_token)])


@router.get(ENGINE_PATH, response_class=HTMLResponse, summary="The engine facts every rule relies on",
            description="docs/engine.md as HTML; rule pages link their citations to its anchors.")
async def engine_page() -> HTMLResponse:
    return HTMLResponse(engine_html())
