"""``md5lint check`` without the command line: inputs -> plans -> groups -> the pipeline -> a report.

``app/cli.py`` parses the arguments into a ``CheckRequest`` and prints what ``run`` returns.

Inputs that cannot be read get an MD903 unreadable-file report in their place (app/inputs.py); the
special files and outward symlinks a folder walk skips are returned as ``Outcome.skipped`` notices.
Groups (app/jobs.py) are merged where files pair across folders: files a ``[tool.md5lint.pairs]``
entry names together and, with disk pairing (app/pairing.py), the files of a folder that holds anims
(they share the folder's meshes on disk) and files that a ``.def`` found on disk near the inputs
names together. So a mesh and an anim that pair are in one group, the anim is reported against the
checked mesh and the mesh side never reports it again, and a file on disk is read once. The groups
do not depend on ``--jobs``, so neither does the output.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from app import jobs
from app.baseline import Baseline, BaselineError
from app.config import Config, Discovery
from app.errors import UsageError
from app.inputs import Problem, collect, read_stdin as _read_stdin, unmatched, unreadable_report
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
    fix: bool = False               # --fix: apply the fixes, write the changed files
    unsafe_fixes: bool = False      # --unsafe-fixes: unsafe fixes too
    diff: bool = False              # --diff: the fixes as a unified diff; nothing written


@dataclass
class Outcome:
    report: object                  # schemas.report.Report
    items: list
    exit_code: int
    crashed: list[str]
    baseline_written: int | None = None
    skipped: list = field(default_factory=list)    # app.inputs.Skipped notices
    fixes: object | None = None     # app.fix.FixRun (--fix, --diff)
    warnings: list = field(default_factory=list)   # inputs that match no model file (app.inputs.unmatched)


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
            try:
                config = base.with_cli(**self.req.overrides)
                plan = config.plan(disk=True, inline_suppressions=self.req.inline_suppressions,
                                   baseline=self._baseline)
            except ConfigError as e:
                raise UsageError(str(e)) from None
            self._by_layer[key] = (config, plan)
        return self._by_layer[key]


@dataclass
class _Work:
    items: list = field(default_factory=list)       # jobs.Item
    problems: list = field(default_factory=list)    # (index, plan, Problem)
    skipped: list = field(default_factory=list)
    warnings: list = field(default_factory=list)


def _work(req: CheckRequest, plans: _Plans, read_stdin) -> _Work:
    got = collect(req.paths, mesh=req.mesh, stdin_name=req.stdin_name, read_stdin=read_stdin,
                  respect_gitignore=lambda p: plans.layer(p)[0].respects_gitignore, force_exclude=req.force_exclude)
    out = _Work()
    index = 0
    for s in got.entries:
        from_disk = isinstance(s, Problem) or s.read_from is not None
        config, plan = plans.layer(s.path if from_disk or s.path != "-" else None)
        # `exclude` skips files found in folders; named files too with --force-exclude (pre-commit)
        if from_disk and config.excludes(s.path) and (not s.explicit or req.force_exclude):
            continue
        if isinstance(s, Problem):
            out.problems.append((index, plan, s))
        else:
            out.items.append(jobs.Item(index=index, path=s.path, plan=plan, read_from=s.read_from,
                                       data=s.data, kind=s.kind, size=s.size, explicit=s.explicit))
        index += 1
    out.skipped = [s for s in got.skipped if not plans.layer(s.path)[0].excludes(s.path)]
    out.warnings = unmatched(got, lambda p: plans.layer(p)[0].excludes(p), out.items)
    return out


# ---- groups that pair through the disk ---------------------------------------------------------

class _Sets:
    def __init__(self, n: int):
        self.parent = list(range(n))

    def find(self, i: int) -> int:
        while self.parent[i] != i:
            self.parent[i] = self.parent[self.parent[i]]
            i = self.parent[i]
        return i

    def union(self, members) -> None:
        members = [self.find(m) for m in members]
        for m in members[1:]:
            a, b = sorted((members[0], m))
            self.parent[b] = a


def _folder_links(items: list) -> list[list]:
    """The files of each folder that holds anims: they share the folder's meshes on disk."""
    folders: dict[tuple[int, str], list] = {}
    for it in items:
        folders.setdefault((id(it.plan), os.path.dirname(os.path.abspath(it.path))), []).append(it)
    return [m for m in folders.values() if any(it.kind == "md5anim" for it in m)]


def _config_links(models: list) -> list[list]:
    """The files each [tool.md5lint.pairs] entry names together."""
    from app.pairing import config_links
    out: list[list] = []
    for plan in {id(it.plan): it.plan for it in models if it.plan.pairs}.values():
        mine = [it for it in models if it.plan is plan]
        found = config_links(plan.pairs, plan.root, [(it.path, it.kind) for it in mine])
        out.extend([mine[k] for k in group] for group in found)
    return out


def _def_links_on_disk(items: list, models: list) -> list[list]:
    """The files each .def found on disk near them names together (the .def inputs: app/jobs.py)."""
    from app.disk import Disk
    disk = Disk()
    disk.add_roots(it.path for it in models)
    known = {os.path.realpath(it.path) for it in items if it.read_from}
    near = disk.defs_near([it.path for it in models], known)
    found = [jobs.Item(index=-1, path=p, plan=None, data=doc.source.data, kind="def") for p, doc in near]
    return [linked for d, linked in jobs.def_links(items + found) if d.index == -1]


def _links(items: list) -> list[list]:
    """Lists of items that pair across groups: through a [tool.md5lint.pairs] entry (always) and,
    with disk pairing, through the disk (see the module docstring)."""
    models = [it for it in items if it.kind in ("md5mesh", "md5anim")]
    links = _config_links(models)
    on_disk = [it for it in items if it.plan.disk and it.read_from]
    if on_disk:
        disk_models = [it for it in on_disk if it.kind in ("md5mesh", "md5anim")]
        links += _folder_links(on_disk) + _def_links_on_disk(on_disk, disk_models)
    return links


def _merge(groups: list, links: list[list]) -> list:
    """Groups joined where a link holds items of the same plan in several of them."""
    where = {id(it): g for g, group in enumerate(groups) for it in group.items}
    sets = _Sets(len(groups))
    for linked in links:
        same_plan: dict[int, list[int]] = {}
        for it in linked:
            if id(it) in where:
                same_plan.setdefault(id(it.plan), []).append(where[id(it)])
        for members in same_plan.values():
            sets.union(members)
    merged: dict[int, jobs.Group] = {}
    for g, group in enumerate(groups):
        merged.setdefault(sets.find(g), jobs.Group(plan=group.plan)).items.extend(group.items)
    for group in merged.values():
        group.items.sort(key=lambda it: it.index)
    return sorted(merged.values(), key=lambda g: g.items[0].index)


def _groups(items: list, mesh: str | None) -> list:
    groups = jobs.make_groups(items, mesh=mesh)
    if mesh is not None or len(groups) < 2:
        return groups
    return _merge(groups, _links(items))


def usable_jobs(asked: int | None) -> int:
    """``--jobs``, clamped to the CPUs this process may use (default: all of them)."""
    cpus = jobs.default_jobs()
    return max(1, min(asked or cpus, cpus))


def run(req: CheckRequest, read_stdin=_read_stdin) -> Outcome:
    plans = _Plans(req)
    fixing = req.fix or req.diff
    if fixing and req.write_baseline:
        raise UsageError("--write-baseline records findings; it cannot be combined with --fix or --diff")
    work = _work(req, plans, read_stdin)
    items = work.items
    groups = _groups(items, items[0].path if req.mesh and items else None)
    through = not req.write_baseline
    fixed = None
    if fixing:
        fixed = _fix(req, plans, groups)
        by_index = {it.index: it for it in items}
        reports = [(by_index[r.index], r.report) for r in fixed.results]
        for r in fixed.results:
            if r.data is not None:         # stdin: the report's source lines are the fixed bytes
                by_index[r.index].data = r.data
    else:
        reports = list(zip(items, jobs.run(groups, usable_jobs(req.jobs), through_baseline=through)))
    for i, plan, p in work.problems:       # what could not be read: an MD903 report in its place
        reports.append((jobs.Item(index=i, path=p.path, plan=plan),
                        unreadable_report(plan, p.path, p.kind, p.reason, through)))
    reports.sort(key=lambda t: t[0].index)
    written = None
    if req.write_baseline:
        from app import baseline
        from app.pipeline import finish_report
        try:
            written = baseline.write(Path(req.write_baseline), [fr for _, fr in reports])
        except BaselineError as e:
            raise UsageError(str(e)) from None
        for it, fr in reports:
            finish_report(it.plan, fr)
    frs = [fr for _, fr in reports]
    bad = crashed(frs)
    if req.diff:       # --diff: whether anything would change (as ruff's --diff)
        failed = bool(fixed.changed)
    else:              # the findings that remain
        failed = any(fails(fr, it.plan.fail_on) for it, fr in reports)
    code = 2 if bad or (fixed is not None and fixed.failed) else (1 if failed else 0)
    return Outcome(make_report(frs), items, code, bad, written, work.skipped, fixed, warnings=work.warnings)


def _fix(req: CheckRequest, plans: _Plans, groups: list):
    """Fix each group (app/fix.py), with the fix selection of its configuration; a file whose real
    path leaves the checked folders (a symlink) is checked but not written."""
    from app import fix
    configs = {id(plan): config for config, plan in plans._by_layer.values()}
    roots = _write_roots(req)
    fix_jobs = []
    for g in groups:
        config = configs[id(g.plan)]
        selection = fix.Selection(unsafe=req.unsafe_fixes,
                                  fixable=config.fixable if config.fixable is not None else ("ALL",),
                                  unfixable=config.unfixable)
        locked = {it.index: why for it in g.items
                  if it.read_from is not None and (why := fix.outside_roots(it.read_from, roots))}
        fix_jobs.append(fix.FixJob(g, selection, write=not req.diff, locked=locked))
    return fix.FixRun(fix.run_jobs(fix_jobs, usable_jobs(req.jobs)), diff_mode=req.diff,
                      unsafe=req.unsafe_fixes)


def _write_roots(req: CheckRequest) -> list[str]:
    """Where --fix may write: the real paths of the folders named on the command line and of the
    folders of the files named there (a folder walk only takes files inside the named folders)."""
    roots = set()
    for p in [*(req.paths or ["."]), req.mesh]:
        if not p or p == "-":
            continue
        folder = p if os.path.isdir(p) else os.path.dirname(os.path.abspath(p))
        roots.add(os.path.realpath(folder))
    return sorted(roots)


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
