"""Rule documentation from the registry: ``md5lint rule``, RULES.md and the README catalogue.

``python -m app.docs`` rewrites RULES.md, the README table between the ``<!-- rules:start -->`` and
``<!-- rules:end -->`` markers (nothing else in the README is touched) and ``app/data/engine.md``
(the copy of docs/engine.md installed with the package, which the service renders at
``/docs/engine``); ``python -m app.docs --check`` exits 1 when any of them is stale
(tests/app/test_docs.py).

Citations. Rule docs cite the engine facts as plain text, ``docs/engine.md §2.3`` (several:
``§2.2, §2.3``; a bare ``§5.5`` also means docs/engine.md) and ``checklist M21`` (the table of
docs/engine.md §11). The renderers turn them into links (``link_citations``) to the heading's anchor,
computed from docs/engine.md's headings exactly as GitHub computes them (``github_anchor``):

- RULES.md (in the repository): ``docs/engine.md#23-what-the-mesh-loader-does-not-check``, rules
  ``#md405-weight-sum-not-one``; the README catalogue: ``RULES.md#md405-weight-sum-not-one``;
- the service's pages (app/api/ruledocs.py): ``/docs/engine#23-...`` and ``/rules/MD405?format=html``;
- everything that leaves the repository (SARIF ``helpUri`` and help markdown, ``md5lint rule``, the
  JSON ``url``): absolute links only when ``MD5LINT_DOCS_URL`` names where the repository's files are
  published (``docs_base``), else plain text (or a path relative to the repository) -- never a URL
  nobody published.
"""
from __future__ import annotations

import json
import os
import re
import sys
import unicodedata
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable
from urllib.parse import urlsplit

ROOT = Path(__file__).resolve().parent.parent
START, END = "<!-- rules:start -->", "<!-- rules:end -->"
ENGINE_MD = "docs/engine.md"                   # in the repository
PACKAGED_ENGINE = "app/data/engine.md"         # its copy, installed with the package (package data)
DOCS_URL_ENV = "MD5LINT_DOCS_URL"
_HEADING = re.compile(r"^(?P<title>[A-Z][^\n]*)\n-{3,}\s*$", re.M)


# --- where the docs are published ------------------------------------------------------------

def normalise_docs_url(value: str | None) -> str | None:
    """``MD5LINT_DOCS_URL`` checked: an absolute http(s) URL without query or fragment, no trailing
    ``/``; empty = unset (None). Raises ValueError for anything else."""
    s = (value or "").strip()
    if not s:
        return None
    parts = urlsplit(s)
    if parts.scheme not in ("http", "https") or not parts.netloc or parts.query or parts.fragment:
        raise ValueError(f"{DOCS_URL_ENV} must be an absolute http(s) URL without query or fragment "
                         f"(where the md5lint repository's files are published), got {s!r}")
    return s.rstrip("/")


def docs_base() -> str | None:
    """Where the md5lint repository's files are published (``MD5LINT_DOCS_URL``), so that
    ``{base}/RULES.md#md405-weight-sum-not-one`` and ``{base}/docs/engine.md#23-...`` resolve (for a
    GitHub repository: its address + ``/blob/`` + a commit); None when unset (absolute links are then
    left out). A bad value is a usage error (exit code 2)."""
    try:
        return normalise_docs_url(os.environ.get(DOCS_URL_ENV))
    except ValueError as e:
        from app.errors import UsageError
        raise UsageError(str(e)) from None


# --- GitHub heading anchors --------------------------------------------------------------------

_INLINE_MARKUP = re.compile(r"!?\[([^\]]*)\]\([^)]*\)|<[^>]+>|(`+)(.+?)\2|\*\*|__|\*")


def heading_text(raw: str) -> str:
    """The text a Markdown heading renders as: code spans keep their content, links their text,
    emphasis markers and HTML tags go."""
    def repl(m: re.Match) -> str:
        if m.group(1) is not None:
            return m.group(1)
        if m.group(3) is not None:
            return m.group(3).strip() if m.group(3).strip() else m.group(3)
        return ""
    return _INLINE_MARKUP.sub(repl, raw).strip()


def _word_char(c: str) -> bool:
    # Ruby's \p{Word}, which GitHub keeps: letters, marks, decimal and letter numbers, connectors
    cat = unicodedata.category(c)
    return cat[0] in "LM" or cat in ("Nd", "Nl", "Pc")


def github_anchor(heading: str) -> str:
    """The anchor GitHub gives a heading (html-pipeline's TableOfContentsFilter): the rendered text
    lowercased, every character that is not a letter, mark, number, ``_``, ``-`` or space removed,
    each space turned into ``-``. (A repeated anchor gets ``-1``, ``-2`` ... : ``heading_anchors``.)
    ``"2.3 What the mesh loader does not check"`` -> ``23-what-the-mesh-loader-does-not-check``."""
    text = heading_text(heading).lower()
    return "".join(c for c in text if c in "- " or _word_char(c)).replace(" ", "-")


@dataclass(frozen=True)
class Heading:
    level: int
    title: str          # the rendered text
    anchor: str
    line: int           # 1-based
    number: str = ""    # the section number it starts with ("2.3", "11"), if any


_ATX = re.compile(r"^ {0,3}(#{1,6})(?:[ \t]+(.*?))?(?:[ \t]+#+)?[ \t]*$")
_FENCE = re.compile(r"^ {0,3}(`{3,}|~{3,})")
_NUMBER = re.compile(r"^(\d+(?:\.\d+)*)\.?(?=\s|$)")


def heading_anchors(markdown: str) -> list[Heading]:
    """Every ATX heading of a Markdown document (not those in fenced code) with its GitHub anchor,
    repeated anchors numbered as GitHub numbers them."""
    out: list[Heading] = []
    seen: dict[str, int] = {}
    fence = None
    for i, line in enumerate(markdown.splitlines(), 1):
        f = _FENCE.match(line)
        if fence is not None:
            if f and f.group(1)[0] == fence[0] and len(f.group(1)) >= len(fence):
                fence = None
            continue
        if f:
            fence = f.group(1)
            continue
        m = _ATX.match(line)
        if not m:
            continue
        title = heading_text(m.group(2) or "")
        base = github_anchor(title)
        anchor = base
        if base in seen:
            seen[base] += 1
            anchor = f"{base}-{seen[base]}"
        else:
            seen[base] = 0
        num = _NUMBER.match(title)
        out.append(Heading(len(m.group(1)), title, anchor, i, num.group(1) if num else ""))
    return out


# --- docs/engine.md ----------------------------------------------------------------------------

@lru_cache(maxsize=1)
def engine_text() -> str:
    """docs/engine.md as installed with the package (app/data/engine.md, kept identical by
    ``python -m app.docs``); "" if it is missing."""
    try:
        return (ROOT / PACKAGED_ENGINE).read_text(encoding="utf-8")
    except OSError:
        return ""


@lru_cache(maxsize=1)
def engine_sections() -> dict[str, Heading]:
    """docs/engine.md's numbered headings by number ("2.3", "11") and the checklist as "checklist"."""
    out: dict[str, Heading] = {}
    for h in heading_anchors(engine_text()):
        if h.number:
            out.setdefault(h.number, h)
        if h.title.split(" ", 1)[-1].strip().lower() == "checklist":
            out.setdefault("checklist", h)
    return out


def section_title(h: Heading) -> str:
    """"2.3 What the mesh loader does not check" -> "What the mesh loader does not check"."""
    return _NUMBER.sub("", h.title, count=1).strip() if h.number else h.title


# --- citations and links -----------------------------------------------------------------------

@dataclass(frozen=True)
class Links:
    """Where a renderer's links point; None from a function = plain text, no link."""

    engine: Callable[[str], str | None]     # heading anchor ("" = the page) -> URL
    rule: Callable[[object], str | None]    # Rule -> URL of its docs


REPO_LINKS = Links(   # RULES.md at the repository root
    engine=lambda a: f"{ENGINE_MD}#{a}" if a else ENGINE_MD,
    rule=lambda r: f"#{anchor(r)}")
PLAIN = Links(engine=lambda a: None, rule=lambda r: None)


def absolute_links(base: str) -> Links:
    return Links(engine=lambda a: f"{base}/{ENGINE_MD}" + (f"#{a}" if a else ""),
                 rule=lambda r: f"{base}/RULES.md#{anchor(r)}")


def published_links() -> Links:
    """Absolute links when the docs are published (MD5LINT_DOCS_URL), else none."""
    base = docs_base()
    return absolute_links(base) if base else PLAIN


# a code span, a fenced block or an existing link: never rewritten
_PROTECTED = re.compile(r"^ {0,3}(`{3,}|~{3,})[^\n]*\n.*?(?:^ {0,3}\1[ \t]*$|\Z)|(`+).+?\2|!?\[[^\]\n]*\]\([^)\n]*\)",
                        re.S | re.M)
_CITE = re.compile(
    r"(?P<doc>docs/engine\.md)(?:(?P<sp>\s+)§(?P<first>\d+(?:\.\d+)*))?"
    r"|§(?P<sec>\d+(?:\.\d+)*)"
    r"|\b(?P<cl>checklist\s+[A-Z]\d{2})\b")


def citations(text: str) -> list[str]:
    """The docs/engine.md sections a text cites ("2.3", "checklist", "" for the page itself), in
    order of first citation (code spans and fenced blocks are not read)."""
    out: list[str] = []
    for part, protected in _segments(text):
        if protected:
            continue
        for m in _CITE.finditer(part):
            key = m.group("first") or m.group("sec") or ("checklist" if m.group("cl") else "")
            if key not in out:
                out.append(key)
    return out


def _segments(text: str):
    pos = 0
    for m in _PROTECTED.finditer(text):
        if m.start() > pos:
            yield text[pos:m.start()], False
        yield m.group(0), True
        pos = m.end()
    if pos < len(text):
        yield text[pos:], False


def link_citations(markdown: str, links: Links) -> str:
    """``markdown`` with every docs/engine.md citation as a Markdown link (``links`` decides where;
    an unknown section stays plain text). Code and existing links are left alone."""
    secs = engine_sections()

    def url(key: str) -> str | None:
        if key == "":
            return links.engine("")
        h = secs.get(key)
        return links.engine(h.anchor) if h is not None else None

    def repl(m: re.Match) -> str:
        if m.group("doc"):
            if m.group("first"):
                target = url(m.group("first"))
                return f"[{m.group(0)}]({target})" if target else m.group(0)
            target = url("")
            return f"[{m.group(0)}]({target})" if target else m.group(0)
        key = m.group("sec") or "checklist"
        target = url(key)
        return f"[{m.group(0)}]({target})" if target else m.group(0)

    return "".join(part if protected else _CITE.sub(repl, part)
                   for part, protected in _segments(markdown))


def cited_sections(r) -> list[Heading]:
    """The docs/engine.md headings a rule's documentation cites, in section order (unknown numbers
    left out)."""
    secs = engine_sections()
    heads = {secs[k].anchor: secs[k] for k in citations(r.doc or "") if k and k in secs}
    return sorted(heads.values(), key=lambda h: tuple(int(x) for x in h.number.split("."))
                  if h.number else (10 ** 6,))


# --- rule docs -------------------------------------------------------------------------------

def anchor(r) -> str:
    """GitHub's heading anchor for the rule's RULES.md heading ``## MD404 degenerate-triangle``."""
    return github_anchor(f"{r.code} {r.name}")


def rule_url(r) -> str:
    """The rule's entry in RULES.md: absolute when the docs are published (MD5LINT_DOCS_URL), else
    relative to the md5lint repository's root."""
    base = docs_base()
    return f"{base}/RULES.md#{anchor(r)}" if base else f"RULES.md#{anchor(r)}"


def sections(r) -> dict[str, str]:
    """The docstring's sections by title ("" = text before the first section)."""
    text = r.doc or ""
    out: dict[str, str] = {}
    marks = list(_HEADING.finditer(text))
    out[""] = text[: marks[0].start()].strip() if marks else text.strip()
    for i, m in enumerate(marks):
        end = marks[i + 1].start() if i + 1 < len(marks) else len(text)
        out[m.group("title").strip()] = text[m.end(): end].strip()
    return out


def plain_section(r, title: str) -> str:
    return sections(r).get(title, "")


def _md_sections(r, level: int) -> str:
    h = "#" * level
    return _HEADING.sub(lambda m: f"{h} {m.group('title').strip()}\n", (r.doc or "").strip())


def options_rows(r) -> list[dict]:
    rows = []
    for name, f in r.options.model_fields.items():
        default = f.get_default(call_default_factory=True)
        rows.append({"name": name.replace("_", "-"), "default": default,
                     "description": f.description or ""})
    return rows


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return str(v)


FIX_WORDS = {"always": "always available", "sometimes": "sometimes available", "never": "not available"}


def _meta_line(r) -> str:
    sev = r.severity
    if r.kind_severity:
        sev += " (" + ", ".join(f"{lvl} in {k}" for k, lvl in sorted(r.kind_severity.items())) + ")"
    line = f"**Code:** {r.code} · **Name:** `{r.name}` · **Default severity:** {sev} · " \
           f"**Applies to:** {', '.join(r.targets)}"
    if getattr(r, "fix", "never") != "never":
        line += f" · **Fix:** {FIX_WORDS.get(r.fix, r.fix)} (`--fix`)"
    return line


def references_markdown(r, links: Links) -> str:
    """A list of the engine sections the rule's docs cite, with their titles (and links where
    ``links`` gives them)."""
    heads = cited_sections(r)
    if not heads:
        return ""
    items = []
    for h in heads:
        label = f"§{h.number} {section_title(h)}" if h.number else h.title
        target = links.engine(h.anchor)
        items.append(f"- [{label}]({target})" if target else f"- {label}")
    return "\n".join(items)


def rule_markdown(r, heading_level: int = 2, links: Links = REPO_LINKS, references: bool = False) -> str:
    """The rule's documentation as Markdown, its citations linked by ``links``; with ``references``
    a closing list of the cited engine sections by title (for readers without the repository)."""
    h = "#" * heading_level
    parts = [f"{h} {r.code} {r.name}", "", _meta_line(r), "", r.summary, ""]
    body = _md_sections(r, heading_level + 1)
    if body:
        parts += [link_citations(body, links), ""]
    rows = options_rows(r)
    if rows and "Options" not in sections(r):
        parts += [f"{h}# Options", ""]
    if rows:
        parts += ["| option | default | description |", "|---|---|---|"]
        parts += [f"| `{o['name']}` | `{_toml_value(o['default'])}` | {_esc(o['description'])} |" for o in rows]
        parts += ["", "```toml", f"[tool.md5lint.rules.{r.name}]"]
        parts += [f"{o['name']} = {_toml_value(o['default'])}" for o in rows]
        parts += ["```", ""]
    if references:
        refs = references_markdown(r, links)
        if refs:
            where = "" if links.engine("") else " (docs/engine.md in the md5lint repository)"
            parts += [f"{h}# Engine facts cited", "", f"Sections of the engine facts page{where}:", "",
                      refs, ""]
    return "\n".join(parts).rstrip() + "\n"


def rule_text(r) -> str:
    """Plain text for ``md5lint rule NAME`` (and SARIF help.text): the docs as written (citations
    in plain text), then where the rule's docs and the cited engine sections are."""
    base = docs_base()
    sev = r.severity + ("".join(f", {lvl} in {k}" for k, lvl in sorted(r.kind_severity.items())))
    parts = [f"{r.code} {r.name} ({sev}; applies to {', '.join(r.targets)})", "", r.summary, ""]
    if r.doc:
        parts += [r.doc.strip(), ""]
    rows = options_rows(r)
    if rows:
        parts += ["Options (in [tool.md5lint.rules." + r.name + "])", "-" * 7]
        parts += [f"  {o['name']} = {_toml_value(o['default'])}    {o['description']}" for o in rows]
        parts.append("")
    if getattr(r, "fix", "never") != "never":
        parts += [f"Fix: {FIX_WORDS.get(r.fix, r.fix)} (md5lint check --fix)", ""]
    heads = cited_sections(r)
    if heads:
        where = f"{base}/{ENGINE_MD}" if base else \
            f"{ENGINE_MD} in the md5lint repository; /docs/engine on `md5lint serve`"
        parts.append(f"Engine facts cited ({where}):")
        for h in heads:
            label = f"§{h.number} {section_title(h)}" if h.number else h.title
            parts.append(f"  {label}" + (f"  {base}/{ENGINE_MD}#{h.anchor}" if base else ""))
        parts.append("")
    if base:
        parts.append(f"Docs: {rule_url(r)}")
    else:
        parts.append(f"Docs: RULES.md#{anchor(r)} in the md5lint repository; /rules/{r.code} on "
                     "`md5lint serve`")
    return "\n".join(parts).rstrip() + "\n"


def rule_json(r) -> dict:
    return {"code": r.code, "name": r.name, "severity": r.severity,
            "kind_severity": dict(r.kind_severity), "targets": list(r.targets),
            "summary": r.summary, "url": rule_url(r),
            "options": [{**o, "default": o["default"]} for o in options_rows(r)],
            "doc": r.doc}


def _esc(s: str) -> str:
    return s.replace("|", "\\|")


def catalogue_table(link: str = "RULES.md") -> str:
    from rules import registry
    rows = ["| Code | Name | Severity | Applies to | Summary |", "|---|---|---|---|---|"]
    for r in registry.all_rules():
        sev = r.severity + "".join(f", {lvl} in {k}" for k, lvl in sorted(r.kind_severity.items()))
        rows.append(f"| {r.code} | [`{r.name}`]({link}#{anchor(r)}) | {sev} | {', '.join(r.targets)} | "
                    f"{_esc(r.summary)} |")
    return "\n".join(rows) + "\n"


def rules_md() -> str:
    from rules import registry
    rules = registry.all_rules()
    parts = [
        "# md5lint rules",
        "",
        "<!-- Generated by `python -m app.docs` from the rule registry; do not edit by hand. -->",
        "",
        f"{len(rules)} rules. Severities: **error** = the engine refuses the file or crashes; "
        "**warning** = it loads but renders or plays wrong; **info** = portability or style. "
        "Select rules by code (`MD404`), prefix (`MD4`) or name (`degenerate-triangle`); see "
        "`md5lint rule NAME` for the same text in a terminal. Each rule's \"Why it matters\" links "
        f"the sections of the [engine facts]({ENGINE_MD}) it relies on.",
        "",
        catalogue_table(link=""),
    ]
    for r in rules:
        parts.append(rule_markdown(r, heading_level=2, links=REPO_LINKS))
    return "\n".join(parts).rstrip() + "\n"


def render_catalogue(fmt: str) -> str:
    """``md5lint rules``: the catalogue as text, json or markdown."""
    from rules import registry
    rules = registry.all_rules()
    if fmt == "json":
        return json.dumps([rule_json(r) for r in rules], indent=2) + "\n"
    if fmt == "markdown":
        base = docs_base()
        return catalogue_table(f"{base}/RULES.md" if base else "RULES.md")
    w = max((len(r.name) for r in rules), default=4)
    return "\n".join(f"{r.code}  {r.name:<{w}}  {r.severity:<7}  {r.summary}" for r in rules) + "\n"


def render_rule(name: str, fmt: str) -> str:
    """``md5lint rule NAME``: one rule's documentation; UsageError (with suggestions) if unknown."""
    from rules import registry
    r = registry.get(name.strip())
    if r is None:
        import difflib

        from app.errors import UsageError
        names = [x.name for x in registry.all_rules()] + [x.code for x in registry.all_rules()]
        close = difflib.get_close_matches(name, names, n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else "; see `md5lint rules`"
        raise UsageError(f"unknown rule {name!r}{hint}")
    if fmt == "json":
        return json.dumps(rule_json(r), indent=2) + "\n"
    if fmt == "markdown":
        return rule_markdown(r, heading_level=1, links=published_links(), references=True)
    return rule_text(r)


def replace_between_markers(text: str, table: str) -> str | None:
    a, b = text.find(START), text.find(END)
    if a < 0 or b < a:
        return None
    return text[: a + len(START)] + "\n" + table + text[b:]


def _sync(path: Path, want: str, check: bool, stale: list[str]) -> None:
    if not path.is_file() or path.read_text(encoding="utf-8") != want:
        stale.append(str(path))
        if not check:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(want, encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    check = "--check" in args
    root = Path(next((a for a in args if not a.startswith("-")), ROOT))
    stale: list[str] = []
    engine = root / ENGINE_MD
    if engine.is_file():   # first: RULES.md's links are computed from the packaged copy
        _sync(root / PACKAGED_ENGINE, engine.read_text(encoding="utf-8"), check, stale)
        if not check and root.resolve() == ROOT:
            engine_text.cache_clear()
            engine_sections.cache_clear()
    _sync(root / "RULES.md", rules_md(), check, stale)
    readme = root / "README.md"
    if readme.is_file():
        text = readme.read_text(encoding="utf-8")
        new = replace_between_markers(text, catalogue_table())
        if new is None:
            print(f"{readme}: no {START} ... {END} markers; README table not written", file=sys.stderr)
        elif new != text:
            stale.append(str(readme))
            if not check:
                readme.write_text(new, encoding="utf-8")
    if check:
        for s in stale:
            print(f"stale: {s} (run `python -m app.docs`)", file=sys.stderr)
        return 1 if stale else 0
    for s in stale:
        print(f"wrote {s}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
