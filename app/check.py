"""``md5lint check`` without the command line: inputs -> plans -> groups -> the pipeline -> a report.

``app/cli.py`` parses the arguments into a ``CheckRequest`` and prints what ``run`` returns.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from app import jobs
from app.baseline import Baseline, BaselineError
from app.config import Config, Discovery
from app.errors import UsageError
from app.inputs import Source, collect
from app.pipeline import crashed, fails, make_report
from rules.engine import ConfigError


@dataclass
class CheckRequest:
    paths: list[str]
    stdin_name: str | None = None
    mesh: str | None = None
    config: str | None = None
    isolated: bool = False
    overrides: dict = field(default_factory=dict)   # Config.with_cli keywords
    jobs: int | None = None
    inline_suppressions: bool = True
    force_exclude: bool = False
    baseline: str | None = None
    write_baseline: str | None = None


@dataclass
class Outcome:
    report: object                  # schemas.report.Report
    items: list
    exit_code: int
    crashed: list[str]
    baseline_written: int | None = None


class _Plans:
    """One Plan per configuration layer (files without a configuration share the defaults' plan,
    so folders pair)."""

    def __init__(self, req: CheckRequest):
        try:
            self.discovery = Discovery(config=Path(req.config) if req.config else None, isolated=req.isolated)
        except ConfigError as e:
            raise UsageError(str(e)) from None
        self.req = req
        self._by_layer: dict[int, tuple[Config, object]] = {}
        self._baseline = None
        if req.baseline:
            try:
                self._baseline = Baseline.load(Path(req.baseline))
            except BaselineError as e:
                raise UsageError(str(e)) from None

    def layer(self, path: str | None) -> tuple[Config, object]:
        try:
            base = self.discovery.for_path(path)
        except ConfigError as e:
            raise UsageError(str(e)) from None
        key = id(base)
        if key not in self._by_layer:
            config = base.with_cli(**self.req.overrides)
            try:
                plan = config.plan(disk=True, inline_suppressions=self.req.inline_suppressions,
                                   baseline=self._baseline)
            except ConfigError as e:
                raise UsageError(str(e)) from None
            self._by_layer[key] = (config, plan)
        return self._by_layer[key]


def _items(req: CheckRequest, plans: _Plans, read_stdin) -> list[jobs.Item]:
    sources: list[Source] = collect(req.paths, mesh=req.mesh, stdin_name=req.stdin_name, read_stdin=read_stdin)
    items: list[jobs.Item] = []
    for s in sources:
        config, plan = plans.layer(s.path if s.read_from or s.path != "-" else None)
        # `exclude` skips files found in folders; named files too with --force-exclude (pre-commit)
        if s.read_from and config.excludes(s.path) and (not s.explicit or req.force_exclude):
            continue
        items.append(jobs.Item(index=len(items), path=s.path, plan=plan, read_from=s.read_from,
                               data=s.data, kind=s.kind, size=s.size, explicit=s.explicit))
    return items


def run(req: CheckRequest, read_stdin=None) -> Outcome:
    plans = _Plans(req)
    items = _items(req, plans, read_stdin)
    groups = jobs.make_groups(items, mesh=items[0].path if req.mesh and items else None)
    through = not req.write_baseline
    reports = jobs.run(groups, req.jobs or jobs.default_jobs(), through_baseline=through)
    written = None
    if req.write_baseline:
        from app import baseline
        from app.pipeline import finish_report
        try:
            written = baseline.write(Path(req.write_baseline), reports)
        except BaselineError as e:
            raise UsageError(str(e)) from None
        for it, fr in zip(items, reports):
            finish_report(it.plan, fr)
    bad = crashed(reports)
    failed = any(fails(fr, it.plan.fail_on) for it, fr in zip(items, reports))
    code = 2 if bad else (1 if failed else 0)
    return Outcome(make_report(reports), items, code, bad, written)


def show_settings(req: CheckRequest) -> list[str]:
    """The resolved configuration for the first path (``--show-settings``)."""
    import json
    plans = _Plans(req)
    target = next((p for p in req.paths if p != "-"), None) or req.stdin_name
    probe = os.path.join(target, "_") if target and os.path.isdir(target) else target
    config, plan = plans.layer(probe)
    desc = config.describe()
    lines = [f"Settings for {target or os.getcwd()}",
             f"  source: {desc.pop('source') or '(defaults: no configuration file found)'}"]
    lines += [f"  {k}: {json.dumps(v)}" for k, v in desc.items()]
    lines.append(f"  enabled rules ({len(plan.rc.rules)}): {', '.join(r.code + ' ' + r.name for r in plan.rc.rules)}")
    return lines
