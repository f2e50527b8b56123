"""Rule documentation from the registry: ``md5lint rule``, RULES.md and the README catalogue.

``python -m app.docs`` rewrites RULES.md and the README table between the
``<!-- rules:start -->`` and ``<!-- rules:end -->`` markers (nothing else in the README is
touched); ``python -m app.docs --check`` exits 1 when either is stale (tests/test_docs.py).
"""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
START, END = "<!-- rules:start -->", "<!-- rules:end -->"
FALLBACK_URL = "https://github.com/md5lint/md5lint"
_HEADING = re.compile(r"^(?P<title>[A-Z][^\n]*)\n-{3,}\s*$", re.M)


def project_url() -> str:
    """The project's home (package metadata Documentation/Homepage/Repository), else a default."""
    try:
        from importlib.metadata import metadata
        md = metadata("md5lint")
        urls = dict(u.split(",", 1) for u in (md.get_all("Project-URL") or []) if "," in u)
        urls = {k.strip().lower(): v.strip() for k, v in urls.items()}
        for key in ("documentation", "homepage", "repository", "source"):
            if key in urls:
                return urls[key].rstrip("/")
    except Exception:   # not installed, or odd metadata: fall back
        pass
    return FALLBACK_URL


def anchor(r) -> str:
    """GitHub's heading slug for ``## MD404 degenerate-triangle``."""
    return f"{r.code.lower()}-{r.name}"


def rule_url(r) -> str:
    base = project_url()
    if base.endswith(".md") or "/blob/" in base:
        return f"{base}#{anchor(r)}"
    return f"{base}/blob/main/RULES.md#{anchor(r)}"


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


def _meta_line(r) -> str:
    sev = r.severity
    if r.kind_severity:
        sev += " (" + ", ".join(f"{lvl} in {k}" for k, lvl in sorted(r.kind_severity.items())) + ")"
    return f"**Code:** {r.code} · **Name:** `{r.name}` · **Default severity:** {sev} · " \
           f"**Applies to:** {', '.join(r.targets)}"


def rule_markdown(r, heading_level: int = 2) -> str:
    h = "#" * heading_level
    parts = [f"{h} {r.code} {r.name}", "", _meta_line(r), "", r.summary, ""]
    body = _md_sections(r, heading_level + 1)
    if body:
        parts += [body, ""]
    rows = options_rows(r)
    if rows and "Options" not in sections(r):
        parts += [f"{h}# Options", ""]
    if rows:
        parts += ["| option | default | description |", "|---|---|---|"]
        parts += [f"| `{o['name']}` | `{_toml_value(o['default'])}` | {_esc(o['description'])} |" for o in rows]
        parts += ["", "```toml", f"[tool.md5lint.rules.{r.name}]"]
        parts += [f"{o['name']} = {_toml_value(o['default'])}" for o in rows]
        parts += ["```", ""]
    return "\n".join(parts).rstrip() + "\n"


def rule_text(r) -> str:
    """Plain text for ``md5lint rule NAME`` (and SARIF help.text)."""
    sev = r.severity + ("".join(f", {lvl} in {k}" for k, lvl in sorted(r.kind_severity.items())))
    parts = [f"{r.code} {r.name} ({sev}; applies to {', '.join(r.targets)})", "", r.summary, ""]
    if r.doc:
        parts += [r.doc.strip(), ""]
    rows = options_rows(r)
    if rows:
        parts += ["Options (in [tool.md5lint.rules." + r.name + "])", "-" * 7]
        parts += [f"  {o['name']} = {_toml_value(o['default'])}    {o['description']}" for o in rows]
        parts.append("")
    parts.append(f"Docs: {rule_url(r)}")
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
        "`md5lint rule NAME` for the same text in a terminal.",
        "",
        catalogue_table(link=""),
    ]
    for r in rules:
        parts.append(rule_markdown(r, heading_level=2))
    return "\n".join(parts).rstrip() + "\n"


def render_catalogue(fmt: str) -> str:
    """``md5lint rules``: the catalogue as text, json or markdown."""
    from rules import registry
    rules = registry.all_rules()
    if fmt == "json":
        import json
        return json.dumps([rule_json(r) for r in rules], indent=2) + "\n"
    if fmt == "markdown":
        return catalogue_table()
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
        import json
        return json.dumps(rule_json(r), indent=2) + "\n"
    return rule_markdown(r, heading_level=1) if fmt == "markdown" else rule_text(r)


def replace_between_markers(text: str, table: str) -> str | None:
    a, b = text.find(START), text.find(END)
    if a < 0 or b < a:
        return None
    return text[: a + len(START)] + "\n" + table + text[b:]


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    check = "--check" in args
    root = Path(next((a for a in args if not a.startswith("-")), ROOT))
    stale = []
    rules_path = root / "RULES.md"
    want = rules_md()
    if not rules_path.is_file() or rules_path.read_text(encoding="utf-8") != want:
        stale.append(str(rules_path))
        if not check:
            rules_path.write_text(want, encoding="utf-8")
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
