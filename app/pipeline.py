"""The check pipeline: bytes in, FileReports out. The CLI, its ``--jobs`` workers and the REST
worker all call ``check()`` with a Plan (app/plan.py), so their reports are the same by construction.

For a group of files that may pair, in this fixed order:

1. read      each file's kind (``schemas.reader.kind_of``) and Document (``schemas.reader.read``)
2. lint      the single-file rules of its kind (``rules.engine.run_rules``)
3. pair      each anim with its mesh (app/pairing.py); the pair rules on each pair, the mesh-side
             pair rules on each mesh with the anims on disk that pair with it (CLI only), the .def
             rules on each .def
4. inline suppressions (``// md5lint: ignore[...]``) and MD901 unused-suppression (app/suppressions.py)
5. per-file-ignores of the configuration
6. baseline
7. finish    sort by position and apply the per-file cap (``rules.engine.finish``; at most
             ``listed_cap``), once

``fails()``/``verdict()`` decide, from the same reports, the CLI's exit code and the REST verdict.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Iterable

from app import __version__
from app.disk import Disk
from app.pairing import Checked, pair
from app.plan import Plan
from rules.context import LintContext
from rules.engine import INTERNAL_ERROR, RULE_CAP, finish, internal_error, run_rules
from rules.pair import MeshSideContext
from schemas.reader import kind_of, read
from schemas.reader.read import empty_document
from schemas.report import SEVERITY_RANK, FileReport, Report, Tool
from schemas.stats import file_stats


MESH_SIDE_RULES = ("MD605", "MD606")   # the pair rules of the mesh side (rules/pair/__init__.py)

# The most diagnostics one file lists, whatever the configuration: a few thousand findings are
# already more than anyone reads, and a hostile file must not buy a response (or a page) many
# times its own size. The rest are counted per severity (``omitted``), errors listed first.
LISTED_BASE, LISTED_PER_BYTES = 1_000, 200


def listed_cap(size: int, cap: int = 0) -> int:
    """The per-file cap for a file of ``size`` bytes: the configured ``cap`` (0 = none) or the
    safety cap, whichever is smaller."""
    safety = LISTED_BASE + size // LISTED_PER_BYTES
    return min(cap, safety) if cap else safety


@dataclass(frozen=True)
class InputFile:
    path: str                 # as shown in the report (the REST service never opens it)
    data: bytes
    kind: str | None = None   # forced kind; else by extension, else sniffed


@dataclass
class _File:
    """One file while it moves through the pipeline."""

    path: str
    doc: object
    diagnostics: list
    omitted: Counter
    suppressed: int = 0
    paired_mesh: str | None = None
    pairing: str | None = None
    fixes: dict | None = None       # id(diagnostic) -> (diagnostic, Fix), when fixes are collected


def check(plan: Plan, files: list[InputFile], mesh: str | None = None, *,
          through_baseline: bool = True, collect_fixes: bool = False):
    """Check ``files`` together (see the module docstring); ``mesh`` names (by path) the md5mesh
    every anim is checked against, else pairing is automatic. ``through_baseline=False`` stops
    before the baseline and the cap (``--write-baseline`` records what remains there; ``finish_report``
    then completes the pipeline). With ``collect_fixes`` the result is (reports, fixes): fixes maps
    id(diagnostic) -> Fix for the diagnostics of the reports (app/fix.py applies them)."""
    work = [_lint(plan, f, collect_fixes) for f in files]
    _pair(plan, work, mesh)
    for w in work:
        _suppress(plan, w)
    reports = [_report(w) for w in work]
    if through_baseline:
        for fr in reports:
            finish_report(plan, fr)
    if not collect_fixes:
        return reports
    fixes = {id(d): fix for w in work for d, fix in w.fixes.values()}
    return reports, fixes


def _lint(plan: Plan, f: InputFile, collect_fixes: bool = False) -> _File:
    omitted: Counter = Counter()
    fixes = {} if collect_fixes else None
    kind = kind_of(f.path, f.data[:65536], f.kind)
    try:
        doc = read(f.data, kind)
    except MemoryError:
        raise
    except Exception as e:  # noqa: BLE001 - a reader bug still gets a report (MD902), never a traceback
        doc = empty_document(f.data, kind)
        return _File(f.path, doc, [internal_error("Reading the file", e, plan.rc, doc.source)], omitted, fixes=fixes)
    diags = [] if doc.kind == "def" else run_rules(LintContext(doc), plan.rc, doc.kind, omitted, fixes,
                                                   _rule_cap(len(f.data), collect_fixes))
    return _File(f.path, doc, diags, omitted, fixes=fixes)


def _rule_cap(size: int, collect_fixes: bool = False) -> int:
    """Findings built per rule and file: never more than the file can list (past that, a finding
    is only counted, so a flood of one defect costs no locating), all of them when fixing."""
    return RULE_CAP if collect_fixes else min(RULE_CAP, listed_cap(size))


def _pair(plan: Plan, work: list[_File], mesh: str | None) -> None:
    disk = Disk(whole_anims=plan.disk_bounds) if plan.disk else None
    mesh_side = any(plan.rc.enabled(code) for code in MESH_SIDE_RULES)
    pairings = pair([Checked(w.path, w.doc) for w in work], mesh, disk, pairs=plan.pairs, root=plan.root,
                    mesh_side=mesh_side)
    mesh_caches: dict[int, dict] = {}    # per mesh: analyses every anim paired with it shares
    for i, p in pairings.anims.items():
        w = work[i]
        w.paired_mesh, w.pairing = p.mesh_path, p.how
        ctx = LintContext(w.doc, mesh=p.mesh, mesh_path=p.mesh_path,
                          mesh_cache=mesh_caches.setdefault(id(p.mesh), {}))
        w.diagnostics.extend(run_rules(ctx, plan.rc, "pair", w.omitted, w.fixes,
                                       _rule_cap(len(w.doc.source.data), w.fixes is not None)))
    for i, anims in pairings.meshes.items():    # the mesh side: the anims on disk that pair with it
        w = work[i]
        w.pairing = mesh_side_pairing(anims)
        w.diagnostics.extend(run_rules(MeshSideContext(w.doc, w.path, anims), plan.rc, "pair", w.omitted))
    for i, w in enumerate(work):
        if w.doc.kind == "def":
            ctx = LintContext(w.doc, missing_refs=pairings.missing.get(i, frozenset()))
            w.diagnostics.extend(run_rules(ctx, plan.rc, "def", w.omitted))


def mesh_side_pairing(anims) -> str:
    """The pairing line of a mesh checked against the anims on disk that pair with it."""
    return (f"{len(anims)} anim{'s' if len(anims) != 1 else ''} on disk: "
            + ", ".join(f"{a.path} ({a.how})" for a in anims))


def _suppress(plan: Plan, w: _File) -> None:
    if plan.inline_suppressions:
        from app import suppressions
        w.diagnostics, n = suppressions.apply(w.diagnostics, w.doc, plan.rc, w.omitted)
        w.suppressed += n
    ignored = plan.ignored_for(w.path)
    if ignored:
        from rules import registry
        kept = [d for d in w.diagnostics
                if not any(registry.matches(s, r) for s in ignored if (r := registry.get(d.code)) is not None)]
        w.suppressed += len(w.diagnostics) - len(kept)
        w.diagnostics = kept


def _report(w: _File) -> FileReport:
    return FileReport(path=w.path, kind=w.doc.kind, stats=file_stats(w.doc), diagnostics=w.diagnostics,
                      paired_mesh=w.paired_mesh, pairing=w.pairing, omitted=dict(w.omitted),
                      suppressed=w.suppressed)


def finish_report(plan: Plan, fr: FileReport) -> None:
    """The last steps, in place: the baseline, then sorting and the per-file cap (``listed_cap``)."""
    diags = fr.diagnostics
    if plan.baseline is not None:
        diags, n = plan.baseline.filter(fr.path, diags)
        fr.suppressed += n
    size = fr.stats.bytes if fr.stats is not None and fr.stats.bytes is not None else 0
    kept, dropped = finish(diags, listed_cap(size, plan.cap))
    omitted = Counter(fr.omitted)
    omitted.update(dropped)
    fr.diagnostics = kept
    fr.omitted = {k: v for k, v in omitted.items() if v}
    fr.truncated = bool(fr.omitted)


def make_report(file_reports: list[FileReport]) -> Report:
    return Report(tool=Tool(version=__version__), files=file_reports,
                  summary=Report.summarise(file_reports))


def fails(fr: FileReport, fail_on: str) -> bool:
    """True when a diagnostic of the file (listed or only counted) is at or above ``fail_on``."""
    if fail_on == "never":
        return False
    threshold = SEVERITY_RANK[fail_on]
    levels = {d.severity for d in fr.diagnostics} | {k for k, v in fr.omitted.items() if v}
    return any(SEVERITY_RANK[s] >= threshold for s in levels)


def verdict(results: Iterable[tuple[FileReport, str]]) -> str:
    """``invalid`` when any (report, fail_on) pair fails, else ``valid``."""
    return "invalid" if any(fails(fr, fail_on) for fr, fail_on in results) else "valid"


def crashed(reports: Iterable[FileReport]) -> list[str]:
    """Paths of the files on which a check crashed (MD902): an internal failure, never a success."""
    return [fr.path for fr in reports if any(d.code == INTERNAL_ERROR for d in fr.diagnostics)]
