"""Inline suppressions and MD901 unused-suppression.

``// md5lint: ignore[rule-or-code, ...] -- reason`` hides matching diagnostics that start on the
comment's line or the next line; ``// md5lint: ignore-file[...]`` hides them in the whole file.
Entries are rule names, codes, code prefixes or ``ALL`` (rules.registry.matches). A ``//`` inside a
quoted string or inside a ``/* */`` comment is not a suppression. Each entry that matched nothing
is reported as MD901 unused-suppression (when that rule is enabled), at the entry's position.
"""
from __future__ import annotations

import re
from collections import Counter
from dataclasses import dataclass, field

from schemas.report import Diagnostic

# strings and block comments are matched so that a `//` inside them is skipped
_SCAN = re.compile(rb'"[^"\r\n]*"?|/\*.*?(?:\*/|\Z)|//[^\r\n]*', re.S)
_DIRECTIVE = re.compile(rb"//\s*md5lint:\s*(ignore|ignore-file)\s*\[([^\]\r\n]*)\]")
_ENTRY = re.compile(rb"[^,\s]+")

UNUSED_CODE = "MD901"


@dataclass
class Entry:
    selector: str
    start: int          # byte offset of the entry inside the comment
    end: int
    used: int = 0


@dataclass
class Directive:
    file_level: bool
    line: int           # 1-based line of the comment
    entries: list[Entry] = field(default_factory=list)


def parse(data: bytes, source=None, offsets: list[int] | None = None) -> list[Directive]:
    """All suppression directives of a file (fast path: files without ``md5lint:`` have none).

    ``offsets``: where the reader saw ``//`` comments mentioning ``md5lint:`` (it lexes every
    comment), which saves scanning the bytes."""
    if offsets is not None:
        spans = [(o, _line_end(data, o)) for o in offsets]
    elif b"md5lint:" not in data:
        return []
    else:
        spans = [(m.start(), m.end()) for m in _SCAN.finditer(data) if m.group().startswith(b"//")]
    if not spans:
        return []
    if source is None:
        from schemas.source import SourceMap
        source = SourceMap(data)
    out: list[Directive] = []
    for start, end in spans:
        d = _DIRECTIVE.match(data, start, end)
        if not d:
            continue
        line, _ = source.line_col(start)
        directive = Directive(file_level=d.group(1) == b"ignore-file", line=line)
        for e in _ENTRY.finditer(data, d.start(2), d.end(2)):
            directive.entries.append(Entry(e.group().decode("ascii", "replace"), e.start(), e.end()))
        out.append(directive)
    return out


def _line_end(data: bytes, start: int) -> int:
    end = data.find(b"\n", start)
    return len(data) if end < 0 else end


class _Index:
    """The valid entries of some directives, grouped by selector, and which groups match a rule code:
    each distinct selector is matched against each distinct code once, so the cost is linear in
    the entries plus the diagnostics (never entries x diagnostics)."""

    def __init__(self, entries, valid):
        self.groups: dict[str, list[Entry]] = {}
        for e in entries:
            if valid(e.selector):
                self.groups.setdefault(e.selector, []).append(e)
        self._by_code: dict[str, list[list[Entry]]] = {}

    def matching(self, code: str, rule_name: str) -> list[list[Entry]]:
        got = self._by_code.get(code)
        if got is None:
            got = self._by_code[code] = [g for sel, g in self.groups.items() if _matches(sel, code, rule_name)]
        return got


class _Lines:
    """The entries of the line directives by the lines they cover (their own and the next), each
    line's ``_Index`` built when a diagnostic first starts on it."""

    def __init__(self, directives, valid):
        self.valid = valid
        self.entries: dict[int, list[Entry]] = {}
        for d in directives:
            if not d.file_level:
                self.entries.setdefault(d.line, []).extend(d.entries)
                self.entries.setdefault(d.line + 1, []).extend(d.entries)
        self.indexes: dict[int, _Index] = {}

    def matching(self, line: int, code: str, rule_name: str) -> list[list[Entry]]:
        if line not in self.entries:
            return []
        if line not in self.indexes:
            self.indexes[line] = _Index(self.entries[line], self.valid)
        return self.indexes[line].matching(code, rule_name)


def apply(diagnostics: list[Diagnostic], doc, rc, omitted: Counter | None = None) -> tuple[list[Diagnostic], int]:
    """Drop the diagnostics the document's inline suppressions hide; add MD901 for unused entries
    (when ``rc``, a rules.engine.ResolvedConfig, enables it; past RULE_CAP they are counted in
    ``omitted``). Returns (kept, suppressed count)."""
    source = doc.source
    directives = parse(source.data, source, doc.directive_offsets)
    if not directives:
        return diagnostics, 0
    valid = _selector_check()
    whole_file = _Index([e for d in directives if d.file_level for e in d.entries], valid)
    lines = _Lines(directives, valid)
    kept, suppressed = _hide(diagnostics, whole_file, lines)
    if rc.enabled(UNUSED_CODE):
        kept.extend(_unused_diagnostics(directives, valid, doc, rc, omitted))
    return kept, suppressed


def _selector_check():
    """``registry.is_valid_selector``, each selector checked once."""
    from rules import registry
    known: dict[str, bool] = {}

    def valid(sel: str) -> bool:
        if sel not in known:
            known[sel] = registry.is_valid_selector(sel)
        return known[sel]
    return valid


def _hide(diagnostics: list[Diagnostic], whole_file: _Index, lines: _Lines) -> tuple[list[Diagnostic], int]:
    """(the diagnostics no entry hides, how many were hidden); marks the entries that hid one as
    used. MD901 itself is never hidden, but the entries that match it count as used."""
    used: set[int] = set()          # id() of the entry groups that hid something
    kept: list[Diagnostic] = []
    suppressed = 0
    for diag in diagnostics:
        hits = whole_file.matching(diag.code, diag.rule) + lines.matching(diag.line, diag.code, diag.rule)
        for g in hits:
            used.add(id(g))
        if hits and diag.code != UNUSED_CODE:
            suppressed += 1
        else:
            kept.append(diag)
    for index in (whole_file, *lines.indexes.values()):
        for g in index.groups.values():
            if id(g) in used:
                for e in g:
                    e.used = 1
    return kept, suppressed


def _unused_diagnostics(directives, valid, doc, rc, omitted: Counter | None) -> list[Diagnostic]:
    """MD901 for every entry that matched nothing: no more than the file can list (as for any rule:
    ``pipeline.listed_cap``, at most RULE_CAP), the rest counted in ``omitted``."""
    from app.pipeline import listed_cap
    from rules import registry
    from rules.engine import RULE_CAP, diagnostic
    rule = registry.get(UNUSED_CODE)
    level = rc.level(rule, doc.kind)
    cap = min(RULE_CAP, listed_cap(len(doc.source.data)))
    out: list[Diagnostic] = []
    for n, f in enumerate(_unused(directives, valid)):
        if n >= cap:
            if omitted is not None:
                omitted[level] += 1
            continue
        out.append(diagnostic(rule, f, doc.source, level))
    return out


def _matches(selector: str, code: str, rule_name: str) -> bool:
    from rules import registry
    r = registry.get(code)
    if r is None:
        return selector in (code, rule_name)
    return registry.matches(selector, r)


def _unused(directives, valid):
    """A Finding for every entry that matched nothing."""
    from rules.base import Finding
    for di, d in enumerate(directives):
        what = "ignore-file" if d.file_level else "ignore"
        for ei, e in enumerate(d.entries):
            if e.used:
                continue
            if not valid(e.selector):
                msg = f"Suppression names an unknown rule or code {e.selector[:60]!r}"
            elif d.file_level:
                msg = f"Unused suppression: no {e.selector} diagnostic in this file"
            else:
                msg = f"Unused suppression: no {e.selector} diagnostic on this line or the next"
            yield Finding(msg, start=e.start, end=e.end, path=f"suppressions[{di}].{what}[{ei}]")
