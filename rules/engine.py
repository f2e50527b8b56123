"""The engine: run the selected rules on a document, stamp code and severity, sort, cap."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from pydantic import ValidationError

from rules import registry
from rules.base import Finding, Rule
from rules.config import LintConfig
from rules.context import LintContext
from schemas.document import Document
from schemas.lexer import locate_token
from schemas.report import SEVERITY_RANK, Diagnostic


class ConfigError(ValueError):
    """A configuration that names unknown rules or gives bad option values."""


@dataclass(frozen=True)
class ResolvedConfig:
    rules: tuple[Rule, ...]
    severity: dict[str, str]        # rule code -> forced severity
    options: dict[str, object]      # rule code -> Options instance
    max_diagnostics: int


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
    options: dict[str, object] = {}
    for r in all_rules:
        raw: dict = {}
        for key in (r.code, r.name):
            raw.update(config.options.get(key, {}))
        try:
            options[r.code] = r.options(**raw)
        except ValidationError as e:
            msgs = "; ".join(f"{'.'.join(map(str, err['loc']))}: {err['msg']}" for err in e.errors())
            raise ConfigError(f"bad options for rule {r.name}: {msgs}") from None
    for key in config.options:
        if registry.get(key) is None:
            raise ConfigError(f"options given for unknown rule {key!r}")
    return ResolvedConfig(tuple(enabled), severity, options, config.max_diagnostics)


def _diagnostic(r: Rule, f: Finding, doc: Document, level: str) -> Diagnostic:
    start, end = f.start, f.end
    if f.token is not None:
        start, end = locate_token(doc.source.data, f.start, f.token)
    span = doc.source.span(start, end)
    return Diagnostic(code=r.code, rule=r.name, severity=level, message=f.message,
                      line=span.line, column=span.column, end_line=span.end_line,
                      end_column=span.end_column, path=f.path)


INTERNAL_ERROR = "MD902"


RULE_CAP = 10_000   # diagnostics listed per rule and file; beyond that they are only counted


def run_rules(ctx: LintContext, rc: ResolvedConfig, target: str,
              omitted: dict[str, int] | None = None) -> list[Diagnostic]:
    """Run every selected rule for ``target``. A rule that raises loses only its own findings:
    the failure is reported as MD902 internal-error and the other rules still run.

    A rule's findings past ``RULE_CAP`` in one file (hostile or wildly broken input) are counted
    per severity into ``omitted`` instead of being listed, so memory stays bounded and the counts
    stay exact."""
    doc = ctx.doc
    out: list[Diagnostic] = []
    for r in rc.rules:
        if target not in r.targets or r.code == INTERNAL_ERROR:
            continue
        default = r.default_severity(doc.kind)
        found: list[Diagnostic] = []
        try:
            for f in r.check(ctx, rc.options[r.code]):
                level = rc.severity.get(r.code) or f.severity or default
                if len(found) >= RULE_CAP:
                    if omitted is not None:
                        omitted[level] = omitted.get(level, 0) + 1
                    continue
                found.append(_diagnostic(r, f, doc, level))
        except Exception as e:  # noqa: BLE001 - a bug in one check must not lose the report
            found = [_internal_error(r, e, rc)]
        out.extend(found)
    return out


def _internal_error(failed: Rule, e: Exception, rc: ResolvedConfig) -> Diagnostic:
    meta = registry.get(INTERNAL_ERROR)
    text = f"{type(e).__name__}: {e}"
    if len(text) > 200:
        text = text[:197] + "..."
    return Diagnostic(code=INTERNAL_ERROR, rule=meta.name if meta else "internal-error",
                      severity=rc.severity.get(INTERNAL_ERROR, "error"),
                      message=f"Check {failed.name} failed on this file ({text}); the file was not fully "
                              "checked. Please report this bug with the file",
                      line=1, column=1, end_line=1, end_column=2, path="")


def finish(diags: Iterable[Diagnostic], max_diagnostics: int = 0) -> list[Diagnostic]:
    """Sort by position; when capped, keep the most severe first so no error hides behind warnings."""
    diags = list(diags)
    if max_diagnostics and len(diags) > max_diagnostics:
        diags.sort(key=lambda d: (-SEVERITY_RANK[d.severity], d.line, d.column, d.code))
        diags = diags[:max_diagnostics]
    diags.sort(key=lambda d: (d.line, d.column, d.code, d.path))
    return diags


def lint(doc: Document, config: LintConfig | ResolvedConfig | None = None,
         omitted: dict[str, int] | None = None) -> list[Diagnostic]:
    rc = config if isinstance(config, ResolvedConfig) else resolve(config)
    ctx = LintContext(doc)
    return finish(run_rules(ctx, rc, doc.kind, omitted), rc.max_diagnostics)
