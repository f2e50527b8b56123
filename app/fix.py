"""Fixing: apply the rules' fixes to a group of files, re-check, repeat until nothing changes.

The check pipeline (app/pipeline.py) runs with fixes collected: every diagnostic that survives
suppressions, per-file-ignores and the baseline may carry a ``Fix`` (rules/base.py) of byte edits.
``fix_group`` keeps the fixes the caller allows (safe ones; unsafe ones with ``unsafe``; only rules
selected by ``fixable`` and not by ``unfixable``), applies them together per file (a fix whose edits
overlap an earlier one waits for the next round, in file order, so the result does not depend on
rule order), reads the result again and repeats, at most ``MAX_ROUNDS`` times. A second run changes
nothing.

A file the reader could not read far enough to fix safely (grammar or lexical errors other than
the ones a fix repairs, another MD5 version, an LFS pointer) is left untouched, with the reason.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from app.pipeline import InputFile, check
from app.plan import Plan
from rules import registry
from rules.base import Edit, Fix

MAX_ROUNDS = 10

# reader findings that leave the file unreadable for fixing (their own repair aside)
BLOCKING = ("unexpected-token", "unexpected-eof", "unterminated-string", "unterminated-comment",
            "invalid-number", "invalid-character", "unsupported-version", "lfs-pointer")


@dataclass
class Selection:
    """Which fixes may be applied."""

    unsafe: bool = False
    fixable: tuple[str, ...] = ("ALL",)      # rule selectors
    unfixable: tuple[str, ...] = ()

    def allows(self, code: str, fix: Fix) -> bool:
        r = registry.get(code)
        if r is None or (not fix.safe and not self.unsafe):
            return False
        return any(registry.matches(s, r) for s in self.fixable) and \
            not any(registry.matches(s, r) for s in self.unfixable)


@dataclass
class FixedFile:
    path: str
    original: bytes
    data: bytes
    applied: Counter = field(default_factory=Counter)     # rule code -> fixes applied
    rounds: int = 0
    refused: str | None = None                            # why the file was left untouched

    @property
    def changed(self) -> bool:
        return self.data != self.original


def fix_group(plan: Plan, files: list[InputFile], mesh: str | None = None,
              selection: Selection | None = None) -> tuple[list[FixedFile], list]:
    """Fix ``files`` (checked together, as the pipeline pairs them). Returns the fixed files and the
    final reports (of the fixed data: what remains)."""
    selection = selection or Selection()
    out = [FixedFile(f.path, f.data, f.data) for f in files]
    current = list(files)
    for _ in range(MAX_ROUNDS):
        reports, fixes = check(plan, current, mesh, collect_fixes=True)
        changed = False
        for i, (fr, ff) in enumerate(zip(reports, out)):
            if ff.refused is not None:
                continue
            blocked = _blocking(fr)
            if blocked:
                ff.refused = blocked
                continue
            chosen = [(d.code, fix) for d in fr.diagnostics
                      for fix in [fixes.get(id(d))] if fix is not None and selection.allows(d.code, fix)]
            data, applied = apply(ff.data, chosen)
            if data != ff.data:
                ff.data = data
                ff.applied.update(applied)
                ff.rounds += 1
                current[i] = InputFile(current[i].path, data, current[i].kind)
                changed = True
        if not changed:
            return out, reports
    return out, check(plan, current, mesh)


def _blocking(fr) -> str | None:
    for d in fr.diagnostics:
        if d.rule in BLOCKING:
            return (f"not fixed: line {d.line}: {d.message} ({d.code} {d.rule}); the file cannot be read "
                    "far enough to fix it safely")
    return None


def apply(data: bytes, fixes: list[tuple[str, Fix]]) -> tuple[bytes, Counter]:
    """Apply the fixes whose edits do not overlap an earlier accepted fix (fixes in the order of
    their first edit; identical Fix objects once). Returns (new data, fixes applied per rule code)."""
    seen: set[int] = set()
    resolved = []
    for code, fix in fixes:
        if id(fix) in seen:
            continue
        seen.add(id(fix))
        edits = sorted(fix.resolve(), key=lambda e: (e.start, e.end))
        if edits:
            resolved.append((edits[0].start, code, edits))
    resolved.sort(key=lambda t: (t[0], t[1]))
    taken: list[Edit] = []
    applied: Counter = Counter()
    for _, code, edits in resolved:
        if any(_overlaps(e, t) for e in edits for t in taken) or _self_overlap(edits):
            continue
        taken.extend(edits)
        applied[code] += 1
    out = bytearray(data)
    for e in sorted(taken, key=lambda e: (e.start, e.end), reverse=True):
        out[e.start:e.end] = e.text
    return bytes(out), applied


def _overlaps(a: Edit, b: Edit) -> bool:
    if a.start == a.end or b.start == b.end:      # an insertion conflicts only at the same point inside
        return a.start == b.start or b.start < a.start < b.end or a.start < b.start < a.end
    return a.start < b.end and b.start < a.end


def _self_overlap(edits: list[Edit]) -> bool:
    return any(_overlaps(x, y) for x, y in zip(edits, edits[1:]))


def unified_diff(path: str, before: bytes, after: bytes) -> str:
    """A unified diff of one file (bytes decoded as latin-1, so every byte shows as one character)."""
    import difflib
    a = before.decode("latin-1").splitlines(keepends=True)
    b = after.decode("latin-1").splitlines(keepends=True)
    return "".join(difflib.unified_diff(a, b, fromfile=f"a/{path}", tofile=f"b/{path}"))
