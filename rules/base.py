"""Rule metadata, the @rule decorator, Finding and Fix.

A rule is one module. Its module docstring is its user documentation (first line = summary,
then the sections What it does / Why it matters / Example / Use instead / Fix / Options). The module
defines one ``check(ctx, options)`` generator decorated with ``@rule(...)``. Rules report facts
(``Finding``), optionally with the repair (``Fix``: byte edits of the file, safe or unsafe); the
engine stamps code and severity and applies selection and caps; app/fix.py applies fixes.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

from pydantic import BaseModel, ConfigDict

TARGETS = ("md5mesh", "md5anim", "md5camera", "unknown", "pair", "def")


class NoOptions(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


FIX_AVAILABILITY = ("never", "sometimes", "always")


@dataclass(frozen=True)
class Edit:
    """Replace the file's bytes [start, end) with ``text`` (an insertion when start == end)."""

    start: int
    end: int
    text: bytes


@dataclass(frozen=True)
class Fix:
    """The repair of one finding: minimal byte edits of the file.

    ``safe``: the engine's behaviour for every part of the file that was already valid is unchanged,
    and the defect is gone; unsafe fixes are the likely intent but change what the engine does.
    ``edits`` may be a callable that computes them, so that costly repairs (recomputed bounds) are
    only computed when fixes are applied."""

    title: str
    safe: bool
    edits: tuple[Edit, ...] | Callable[[], Iterable[Edit]]

    def resolve(self) -> tuple[Edit, ...]:
        return tuple(self.edits() if callable(self.edits) else self.edits)


@dataclass(frozen=True)
class Finding:
    """A located fact reported by a rule.

    ``start``/``end`` are byte offsets. When ``token`` is given, ``start`` is the offset of a
    record's first token and the finding points at the record's ``token``-th token (a
    negative number counts as one token), which the engine resolves lazily.
    ``severity`` may be set only by rules whose documented default differs by case (per file kind,
    or per kind of defect). ``help`` replaces the rule's one-line fix hint for this finding.
    """

    message: str
    start: int
    end: int | None = None
    path: str = ""
    token: int | None = None
    severity: str | None = None
    help: str | None = None
    fix: Fix | None = None


@dataclass(frozen=True)
class Rule:
    code: str
    name: str
    severity: str                 # default severity
    targets: tuple[str, ...]
    summary: str
    doc: str
    options: type[BaseModel]
    check: Callable[..., Iterable[Finding]]
    module: str
    kind_severity: Mapping[str, str] = field(default_factory=dict)
    help: str = ""                # one line: how to fix a finding of this rule
    fix: str = "never"            # whether md5lint can fix its findings: never, sometimes, always

    def default_severity(self, kind: str) -> str:
        return self.kind_severity.get(kind, self.severity)

    def __reduce__(self):
        # pickled by code (plans cross process boundaries): the catalogue is the same in every process
        return (_by_code, (self.code,))


def _by_code(code: str) -> "Rule":
    from rules import registry
    return registry.get(code)


def _split_doc(doc: str | None) -> tuple[str, str]:
    text = (doc or "").strip()
    if not text:
        return "", ""
    first, _, rest = text.partition("\n")
    return first.strip(), rest.strip()


def rule(*, code: str, name: str, severity: str, targets: Iterable[str], help: str,
         options: type[BaseModel] = NoOptions, kind_severity: Mapping[str, str] | None = None,
         fix: str = "never"):
    """Attach rule metadata to a module's ``check`` function (the module docstring is the doc).
    ``help`` is the one-line fix hint every diagnostic of the rule carries; ``fix`` says whether its
    findings come with a Fix (never, sometimes, always)."""

    def wrap(fn):
        mod = sys.modules[fn.__module__]
        summary, doc = _split_doc(mod.__doc__)
        fn.rule = Rule(code=code, name=name, severity=severity, targets=tuple(targets),
                       summary=summary, doc=doc, options=options, check=fn,
                       module=fn.__module__, kind_severity=dict(kind_severity or {}), help=help, fix=fix)
        if fix not in FIX_AVAILABILITY:
            raise ValueError(f"{code}: fix must be one of {FIX_AVAILABILITY}")
        for t in fn.rule.targets:
            if t not in TARGETS:
                raise ValueError(f"{code}: unknown target {t!r}")
        return fn

    return wrap
