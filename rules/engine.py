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


def run_rules(ctx: LintContext, rc: ResolvedConfig, target: str) -> list[Diagnostic]:
    doc = ctx.doc
    out: list[Diagnostic] = []
    for r in rc.rules:
        if target not in r.targets:
            continue
        default = r.default_severity(doc.kind)
        for f in r.check(ctx, rc.options[r.code]):
            level = rc.severity.get(r.code) or f.severity or default
            out.append(_diagnostic(r, f, doc, level))
    return out


def finish(diags: Iterable[Diagnostic], max_diagnostics: int = 0) -> list[Diagnostic]:
    """Sort by position; when capped, keep the most severe first so no error hides behind warnings."""
    diags = list(diags)
    if max_diagnostics and len(diags) > max_diagnostics:
        diags.sort(key=lambda d: (-SEVERITY_RANK[d.severity], d.line, d.column, d.code))
        diags = diags[:max_diagnostics]
    diags.sort(key=lambda d: (d.line, d.column, d.code, d.path))
    return diags


def lint(doc: Document, config: LintConfig | ResolvedConfig | None = None) -> list[Diagnostic]:
    rc = config if isinstance(config, ResolvedConfig) else resolve(config)
    ctx = LintContext(doc)
    return finish(run_rules(ctx, rc, doc.kind), rc.max_diagnostics)
