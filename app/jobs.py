"""Grouping the CLI's input files for pairing, and checking the groups serially or in parallel.

Design (``--jobs N``):

* Pair rules (MD6xx) need an anim and its mesh in the same ``app.pipeline.check`` call, and
  ``Document`` objects (numpy arrays plus the file's bytes) are expensive to pickle. So documents
  never cross a process boundary: the unit of work is a *group* of files that may pair, with its
  Plan; a worker reads the group's files from disk itself, runs the pipeline on them and sends
  back only the small ``FileReport`` objects.
* A group is one folder's files (the sibling heuristic pairs anims with meshes of their folder).
  A folder without both meshes and anims is split into one group per file, which is what lets
  a flat folder of thousands of meshes use every core. Folders whose files a ``.def`` input's
  model decls name are merged with the ``.def``, and ``--mesh`` puts everything into one group.
  Files with different plans (configurations) are never in one group.
* The same groups are used for ``--jobs 1`` (run in-process, in order), so the output is
  identical for every ``N``: reports are put back in input order by index.
* Small runs (a pre-commit hook with a handful of files) never start a pool: below
  ``PARALLEL_MIN_FILES`` files and ``PARALLEL_MIN_BYTES`` bytes the groups run in-process.
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field

from app.plan import Plan

PARALLEL_MIN_FILES = 16
PARALLEL_MIN_BYTES = 8 << 20


@dataclass
class Item:
    index: int                      # position in the output
    path: str                       # as shown in the report
    plan: Plan
    read_from: str | None = None    # where to read it (None: ``data`` is given, e.g. stdin)
    data: bytes | None = None
    kind: str | None = None         # the file's kind (schemas.reader.kind_of)
    size: int = 0
    explicit: bool = True           # named on the command line (not found by walking a folder)


@dataclass
class Group:
    plan: Plan
    items: list[Item] = field(default_factory=list)
    mesh: str | None = None         # --mesh: display path of the explicit mesh


# ---- grouping ------------------------------------------------------------------------------

def _suffixes(items: list[Item]) -> dict[str, list[Item]]:
    by_suffix: dict[str, list[Item]] = {}
    for it in items:
        parts = it.path.replace("\\", "/").lower().split("/")
        for k in range(len(parts)):
            by_suffix.setdefault("/".join(parts[k:]), []).append(it)
    return by_suffix


def def_links(items: list[Item]) -> list[tuple[Item, list[Item]]]:
    """For each .def input: the inputs its model decls name (matched by path suffix)."""
    defs = [it for it in items if it.kind == "def"]
    if not defs:
        return []
    from schemas.defs import normalise, read_def
    by_suffix = _suffixes(items)
    out = []
    for d in defs:
        try:
            data = d.data if d.data is not None else _read(d.read_from)
        except OSError:
            data = b""
        linked: list[Item] = []
        for m in read_def(data).models:
            for ref in [m.mesh] + [p for a in m.anims for p in a.paths]:
                if ref is None:
                    continue
                want = normalise(ref.path).lstrip("./")
                linked.extend(by_suffix.get(want, ()))
                linked.extend(by_suffix.get(want.rsplit("/", 1)[-1], ()))
        out.append((d, linked))
    return out


class _Union:
    def __init__(self, n: int):
        self.parent = list(range(n))

    def find(self, i: int) -> int:
        while self.parent[i] != i:
            self.parent[i] = self.parent[self.parent[i]]
            i = self.parent[i]
        return i

    def union(self, a: int, b: int) -> None:
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[max(ra, rb)] = min(ra, rb)


def make_groups(items: list[Item], *, mesh: str | None = None) -> list[Group]:
    if mesh is not None:
        # one configuration for an explicit pairing: the mesh's
        plan = next((it.plan for it in items if it.path == mesh), items[0].plan if items else None)
        return [Group(plan=plan, items=list(items), mesh=mesh)] if items else []
    sets = _Union(len(items))
    pos = {id(it): n for n, it in enumerate(items)}
    folders: dict[tuple[int, str], list[int]] = {}
    for n, it in enumerate(items):
        folders.setdefault((id(it.plan), os.path.dirname(os.path.abspath(it.path))), []).append(n)
    linked_folders: set[tuple[int, str]] = set()
    for d, linked in def_links(items):
        for it in linked:
            if it.plan is d.plan:
                linked_folders.add((id(it.plan), os.path.dirname(os.path.abspath(it.path))))
                sets.union(pos[id(d)], pos[id(it)])
    for key, members in folders.items():
        kinds = {items[n].kind for n in members}
        if ("md5mesh" in kinds and "md5anim" in kinds) or key in linked_folders or "def" in kinds:
            for n in members[1:]:
                sets.union(members[0], n)
    groups: dict[int, Group] = {}
    for n, it in enumerate(items):
        groups.setdefault(sets.find(n), Group(plan=it.plan)).items.append(it)
    return sorted(groups.values(), key=lambda g: g.items[0].index)


# ---- running ---------------------------------------------------------------------------------

def _read(path: str) -> bytes:
    """An input's bytes, only from a regular file (app.disk.read_regular; raises an OSError)."""
    from app.disk import read_regular
    return read_regular(path)


def run_group(group: Group, through_baseline: bool = True):
    """Check one group (in a worker or in-process): [(index, FileReport)]. A file that cannot be
    read (removed, permissions, no longer a regular file) gets an MD903 report; the others go on."""
    from app.inputs import unreadable_report
    from app.pipeline import InputFile, check
    items, inputs, failed = [], [], []
    for it in group.items:
        try:
            data = it.data if it.data is not None else _read(it.read_from)
        except OSError as e:
            failed.append((it.index, unreadable_report(group.plan, it.path, it.kind, e, through_baseline)))
            continue
        items.append(it)
        inputs.append(InputFile(path=it.path, data=data, kind=it.kind))
    reports = check(group.plan, inputs, group.mesh, through_baseline=through_baseline) if inputs else []
    return [(it.index, fr) for it, fr in zip(items, reports)] + failed


def run(groups: list[Group], jobs: int, *, through_baseline: bool = True) -> list:
    """All FileReports in input order. Parallel when worthwhile (see the module docstring)."""
    import gc
    gc.freeze()    # everything imported so far is permanent: later collections skip it
    gc.enable()
    nfiles = sum(len(g.items) for g in groups)
    nbytes = sum(it.size for g in groups for it in g.items)
    task = functools.partial(run_group, through_baseline=through_baseline)
    results: list = []
    if jobs > 1 and len(groups) > 1 and (nfiles >= PARALLEL_MIN_FILES or nbytes >= PARALLEL_MIN_BYTES):
        results = _run_pool(groups, jobs, task)
    else:
        for g in groups:
            results.extend(task(g))
    results.sort(key=lambda t: t[0])
    return [fr for _, fr in results]


def _run_pool(groups, jobs, task):
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    from rules import registry
    registry.all_rules()   # import every rule module once, before forking
    methods = mp.get_all_start_methods()
    ctx = mp.get_context("fork" if "fork" in methods else None)
    # big groups first so one large file does not start last; results are re-sorted anyway
    order = sorted(groups, key=lambda g: -sum(it.size for it in g.items))
    chunk = max(1, min(64, len(order) // (jobs * 8)))
    results = []
    with ProcessPoolExecutor(max_workers=min(jobs, len(order)), mp_context=ctx) as ex:
        for part in ex.map(task, order, chunksize=chunk):
            results.extend(part)
    return results


def default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:   # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)
