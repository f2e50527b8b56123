"""The engine: resolve a configuration, run the selected rules, and turn findings into diagnostics.

``resolve(LintConfig) -> ResolvedConfig`` validates a configuration once; ``run_rules(ctx, rc,
target)`` runs every selected rule of one target on a LintContext and gives its diagnostics in rule
order (a rule that raises becomes one MD902 internal-error; a rule past ``RULE_CAP`` findings in a
file is counted, not listed); ``diagnostic()`` is the one place a ``Diagnostic`` is built;
``finish(diags, cap)`` sorts a file's diagnostics by position and applies the per-file cap, once,
at the end of the check pipeline (app/pipeline.py).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Iterable

from pydantic import ValidationError

from rules import registry
from rules.base import Finding, Rule
from rules.config import LintConfig
from rules.context import LintContext
from schemas.document import Document
from schemas.report import SEVERITY_RANK, Diagnostic, FixInfo
from schemas.source import SourceMap


class ConfigError(ValueError):
    """A configuration that names unknown rules or gives bad option values."""


@dataclass(frozen=True)
class ResolvedConfig:
    """A validated configuration: the enabled rules, forced severities and each rule's options."""

    rules: tuple[Rule, ...]
    severity: dict[str, str]        # rule code -> forced severity
    options: dict[str, object]      # rule code -> Options instance

    def enabled(self, code: str) -> bool:
        return any(r.code == code for r in self.rules)

    def level(self, r: Rule, kind: str, finding_severity: str | None = None) -> str:
        """The severity a finding of ``r`` in a file of ``kind`` is reported at."""
        return self.severity.get(r.code) or finding_severity or r.default_severity(kind)


def resolve(config: LintConfig | None = None) -> ResolvedConfig:
    config = config or LintConfig()
    all_rules = registry.all_rules()
    for sel in (*config.select, *config.extend_select, *config.ignore, *config.severity):
        if not registry.is_valid_selector(sel):
            raise ConfigError(f"unknown rule or code selector: {sel!r}")
    enabled = [r for r in all_rules
               if any(registry.matches(s, r) for s in (*config.select, *config.extend_select))
               and not any(registry.matches(s, r) for s in config.ignore)]
    severity: dict[str, str] = {}
    for sel, level in config.severity.items():
        for r in all_rules:
            if registry.matches(sel, r):
                severity[r.code] = level
    for key in config.options:
        if registry.get(key) is None:
            raise ConfigError(f"options given for unknown rule {key!r}")
    return ResolvedConfig(tuple(enabled), severity, {r.code: _options(r, config) for r in all_rules})


def _options(r: Rule, config: LintConfig):
    raw: dict = {}
    for key in (r.code, r.name):
        raw.update(config.options.get(key, {}))
    try:
        return r.options(**raw)
    except ValidationError as e:
        msgs = "; ".join(f"{'.'.join(map(str, err['loc']))}: {err['msg']}" for err in e.errors())
        raise ConfigError(f"bad options for rule {r.name}: {msgs}") from None


MESSAGE_MAX = 500   # characters: a message quoting the file (names, strings) stays readable and small


def diagnostic(r: Rule, f: Finding, source: SourceMap, level: str) -> Diagnostic:
    """The one place a Diagnostic is built: a rule's finding, located in the file's source."""
    start, end = f.start, f.end
    if f.token is not None:
        start, end = source.token(f.start, f.token)
    span = source.span(start, end)
    message = f.message if len(f.message) <= MESSAGE_MAX else f.message[:MESSAGE_MAX - 3] + "..."
    fix = None if f.fix is None else FixInfo(applicability="safe" if f.fix.safe else "unsafe", title=f.fix.title)
    return Diagnostic(code=r.code, rule=r.name, severity=level, message=message,
                      line=span.line, column=span.column, end_line=span.end_line,
                      end_column=span.end_column, path=f.path, help=f.help or r.help or None, fix=fix)


INTERNAL_ERROR = "MD902"

RULE_CAP = 10_000   # diagnostics listed per rule and file; beyond that they are only counted


def run_rules(ctx: LintContext, rc: ResolvedConfig, target: str, omitted: Counter,
              fixes: dict | None = None, cap: int = RULE_CAP) -> list[Diagnostic]:
    """Every selected rule for ``target``, in rule order. A rule that raises loses only its own
    findings: the failure is reported as MD902 internal-error and the other rules still run.

    A rule's findings past ``cap`` (at most ``RULE_CAP``) in one file (hostile or wildly broken
    input), and any finding once ``cap`` findings at least as severe are built, are counted per
    severity into ``omitted`` instead of being built and listed (the file could not list them:
    ``finish`` keeps the most severe), so memory and time stay bounded and the counts stay exact. ``fixes`` (when given) collects
    id(diagnostic) -> (diagnostic, Fix) for app/fix.py."""
    doc = ctx.doc
    out: list[Diagnostic] = []
    built = dict.fromkeys(SEVERITY_RANK, 0)     # findings built so far, per severity
    for r in rc.rules:
        if target not in r.targets or r.code == INTERNAL_ERROR:
            continue
        found: list[Diagnostic] = []
        try:
            for f in r.check(ctx, rc.options[r.code]):
                level = rc.level(r, doc.kind, f.severity)
                rank = SEVERITY_RANK[level]
                if len(found) >= cap or sum(n for lv, n in built.items() if SEVERITY_RANK[lv] >= rank) >= cap:
                    omitted[level] += 1     # the file cannot list it: as many as severe are listed already
                    continue
                built[level] += 1
                d = diagnostic(r, f, doc.source, level)
                found.append(d)
                if fixes is not None and f.fix is not None:
                    fixes[id(d)] = (d, f.fix)
        except MemoryError:     # the process's memory ran out: not a bug of this check (the caller decides)
            raise
        except Exception as e:  # noqa: BLE001 - a bug in one check must not lose the report
            found = [internal_error(f"Check {r.name}", e, rc, doc.source)]
        out.extend(found)
    return out


def internal_error(what: str, e: Exception, rc: ResolvedConfig, source: SourceMap) -> Diagnostic:
    """MD902 for a bug: ``what`` ("Check <rule>", "Reading the file") raised ``e`` on this file."""
    meta = registry.get(INTERNAL_ERROR)
    text = f"{type(e).__name__}: {e}"
    if len(text) > 200:
        text = text[:197] + "..."
    message = (f"{what} failed on this file ({text}); the file was not fully checked. Please "
               "report this bug with the file")
    return diagnostic(meta, Finding(message, start=0), source, rc.severity.get(INTERNAL_ERROR, meta.severity))


def lint(doc: Document, config: LintConfig | ResolvedConfig | None = None,
         omitted: Counter | None = None) -> list[Diagnostic]:
    """Every selected single-file rule on one document, sorted by position (a convenience for
    tests and tools; the check pipeline, app/pipeline.py, runs ``run_rules`` and ``finish``)."""
    rc = config if isinstance(config, ResolvedConfig) else resolve(config)
    return finish(run_rules(LintContext(doc), rc, doc.kind, omitted if omitted is not None else Counter()))[0]


def finish(diags: Iterable[Diagnostic], cap: int = 0) -> tuple[list[Diagnostic], Counter]:
    """Sort by position; with a cap keep the ``cap`` most severe (errors first, so no error hides
    behind warnings). Returns (kept, omitted counts per severity)."""
    diags = sorted(diags, key=lambda d: (d.line, d.column, d.code, d.path))
    dropped: Counter = Counter()
    if cap and len(diags) > cap:
        order = sorted(range(len(diags)), key=lambda i: -SEVERITY_RANK[diags[i].severity])
        keep = set(order[:cap])
        dropped.update(diags[i].severity for i in order[cap:])
        diags = [d for i, d in enumerate(diags) if i in keep]
    return diags, dropped
