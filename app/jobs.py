"""Finding input files, grouping them for pairing, and checking the groups serially or in parallel.

Design (``--jobs N``):

* Pair rules (MD6xx) need an anim and its mesh in the same ``app.service.check_files`` call, and
  ``Document`` objects (numpy arrays plus the file's bytes) are expensive to pickle. So documents
  never cross a process boundary: the unit of work is a *group* of files that may pair, and a
  worker reads the group's files from disk itself, checks them with one ``check_files`` call,
  applies inline suppressions and per-file-ignores (which need the bytes) and sends back only the
  small ``FileReport`` objects.
* A group is one folder's files (the sibling heuristic pairs anims with meshes of their folder).
  A folder without both meshes and anims is split into one group per file, which is what lets
  a flat folder of thousands of meshes use every core. Folders whose files a ``.def`` references
  are merged with the ``.def`` (a cheap regex scan of the ``.def`` in the parent), and
  ``--mesh`` puts everything into one group. Files with different configurations are never in
  one group (each ``check_files`` call has one configuration).
* The same groups are used for ``--jobs 1`` (run in-process, in order), so the output is
  identical for every ``N``: reports are put back in input order by index.
* Small runs (a pre-commit hook with a handful of files) never start a pool: below
  ``PARALLEL_MIN_FILES`` files and ``PARALLEL_MIN_BYTES`` bytes the groups run in-process.
* Baseline filtering and the per-file cap run in the parent, after all groups are back.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

MD5_EXTENSIONS = (".md5mesh", ".md5anim", ".md5camera")
DEF_EXTENSION = ".def"
SKIP_DIRS = {".git", ".hg", ".svn", ".venv", "venv", "__pycache__", "node_modules", ".tox",
             ".mypy_cache", ".pytest_cache", ".ruff_cache"}
PARALLEL_MIN_FILES = 16
PARALLEL_MIN_BYTES = 8 << 20

_DEF_REF = re.compile(rb'"?([^\s"{}()]+\.md5(?:mesh|anim))"?', re.I)


@dataclass
class Item:
    index: int                  # position in the output
    path: str                   # as shown in the report
    disk: str | None = None     # where to read it (None: ``data`` is given, e.g. stdin)
    data: bytes | None = None
    kind: str | None = None
    settings_key: int = 0       # index into the run's settings list
    size: int = 0
    explicit: bool = True       # named on the command line (not found by walking a folder)


@dataclass
class Group:
    items: list[Item] = field(default_factory=list)
    settings_key: int = 0
    mesh: str | None = None     # --mesh: display path of the explicit mesh


def walk(folder: str) -> list[str]:
    """MD5 and .def files under a folder, sorted, skipping VCS/virtualenv folders."""
    out: list[str] = []
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS and not d.startswith("."))
        for name in sorted(files):
            low = name.lower()
            if low.endswith(MD5_EXTENSIONS) or low.endswith(DEF_EXTENSION):
                out.append(os.path.join(root, name))
    return out


def _kind_of(path: str, data_head: bytes | None) -> str | None:
    low = path.lower()
    for ext in MD5_EXTENSIONS:
        if low.endswith(ext):
            return ext[1:]
    if low.endswith(DEF_EXTENSION):
        return None
    if data_head is not None:
        from schemas.reader.sniff import sniff_kind
        k = sniff_kind(data_head)
        return None if k == "unknown" else k
    return None


def sniff_file(path: str) -> str | None:
    """Kind of an explicitly named file with another extension (by its content)."""
    if path.lower().endswith(MD5_EXTENSIONS + (DEF_EXTENSION,)):
        return _kind_of(path, None)
    try:
        with open(path, "rb") as fh:
            head = fh.read(65536)
    except OSError:
        return None
    return _kind_of(path, head)


# ---- grouping ------------------------------------------------------------------------------

def _def_links(items: list[Item]) -> list[tuple[Item, list[Item]]]:
    """For each .def input: the inputs it references (matched by path suffix)."""
    defs = [it for it in items if it.path.lower().endswith(DEF_EXTENSION)]
    if not defs:
        return []
    by_suffix: dict[str, list[Item]] = {}
    for it in items:
        p = it.path.replace("\\", "/").lower()
        parts = p.split("/")
        for k in range(len(parts)):
            by_suffix.setdefault("/".join(parts[k:]), []).append(it)
    out = []
    for d in defs:
        try:
            data = d.data if d.data is not None else Path(d.disk).read_bytes()
        except OSError:
            data = b""
        linked: list[Item] = []
        for m in _DEF_REF.finditer(data):
            ref = m.group(1).decode("latin-1").replace("\\", "/").lower().lstrip("./")
            linked.extend(by_suffix.get(ref, ()))
            linked.extend(by_suffix.get(ref.rsplit("/", 1)[-1], ()))
        out.append((d, linked))
    return out


def make_groups(items: list[Item], *, mesh: str | None = None) -> list[Group]:
    from schemas.reader.sniff import kind_from_name
    if mesh is not None:
        # one configuration for an explicit pairing: the mesh's
        key = next((it.settings_key for it in items if it.path == mesh), items[0].settings_key if items else 0)
        return [Group(items=list(items), settings_key=key, mesh=mesh)] if items else []
    parent = {i: i for i in range(len(items))}

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    def union(a, b):
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)

    pos = {id(it): n for n, it in enumerate(items)}
    folders: dict[tuple[int, str], list[int]] = {}
    for n, it in enumerate(items):
        folders.setdefault((it.settings_key, os.path.dirname(os.path.abspath(it.path))), []).append(n)
    linked_folders: set[tuple[int, str]] = set()
    for d, linked in _def_links(items):
        for it in linked:
            if it.settings_key == d.settings_key:
                linked_folders.add((it.settings_key, os.path.dirname(os.path.abspath(it.path))))
                union(pos[id(d)], pos[id(it)])
    for key, members in folders.items():
        kinds = {items[n].kind or kind_from_name(items[n].path) for n in members}
        pairable = ("md5mesh" in kinds and "md5anim" in kinds) or key in linked_folders or \
            any(items[n].path.lower().endswith(DEF_EXTENSION) for n in members)
        if pairable:
            for n in members[1:]:
                union(members[0], n)
    groups: dict[int, Group] = {}
    for n, it in enumerate(items):
        g = groups.setdefault(find(n), Group(settings_key=it.settings_key))
        g.items.append(it)
    return sorted(groups.values(), key=lambda g: g.items[0].index)


# ---- running ---------------------------------------------------------------------------------

_STATE: dict = {}   # per process: settings list and resolved configs


def _init(settings_list, inline: bool = True, resolved: dict | None = None) -> None:
    _STATE["settings"] = settings_list
    _STATE["inline"] = inline
    _STATE["rc"] = dict(resolved or {})


def _rc(key: int):
    rcs = _STATE.setdefault("rc", {})
    if key not in rcs:
        from rules.engine import resolve
        rcs[key] = resolve(_STATE["settings"][key].lint_config())
    return rcs[key]


def run_group(group: Group):
    """Check one group (in a worker or in-process): [(index, FileReport)]."""
    from app.service import InputFile, check_files
    from rules import registry
    rc = _rc(group.settings_key)
    settings = _STATE["settings"][group.settings_key]
    inputs = []
    for it in group.items:
        data = it.data
        if data is None:
            with open(it.disk, "rb") as fh:
                data = fh.read()
        inputs.append(InputFile(path=it.path, data=data, kind=it.kind))
    reports = check_files(inputs, rc, mesh=group.mesh, disk=True,
                          inline_suppressions=_STATE.get("inline", True))
    out = []
    for it, fr in zip(group.items, reports):
        kept, n = list(fr.diagnostics), 0
        ignored = settings.ignored_for(it.path)
        if ignored:
            before = len(kept)
            kept = [d for d in kept
                    if not any(registry.matches(s, registry.get(d.code)) for s in ignored
                               if registry.get(d.code) is not None)]
            n += before - len(kept)
        if n or len(kept) != len(fr.diagnostics):
            from rules.engine import finish
            fr.diagnostics[:] = finish(kept)
        fr.suppressed += n
        out.append((it.index, fr))
    return out


def run(groups: list[Group], settings_list, jobs: int, *, inline: bool = True,
        resolved: dict | None = None) -> list:
    """All FileReports in input order. Parallel when worthwhile (see the module docstring).

    ``resolved`` maps settings index -> an already resolved config (saves resolving twice)."""
    _init(settings_list, inline, resolved)
    import gc
    gc.freeze()    # everything imported so far is permanent: later collections skip it
    gc.enable()
    nfiles = sum(len(g.items) for g in groups)
    nbytes = sum(it.size for g in groups for it in g.items)
    results: list = []
    if jobs > 1 and len(groups) > 1 and (nfiles >= PARALLEL_MIN_FILES or nbytes >= PARALLEL_MIN_BYTES):
        results = _run_pool(groups, settings_list, jobs, inline)
    else:
        for g in groups:
            results.extend(run_group(g))
    results.sort(key=lambda t: t[0])
    return [fr for _, fr in results]


def _run_pool(groups, settings_list, jobs, inline):
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor
    for key in range(len(settings_list)):   # import every rule module once, before forking
        _rc(key)
    methods = mp.get_all_start_methods()
    ctx = mp.get_context("fork" if "fork" in methods else None)
    # big groups first so one large file does not start last; results are re-sorted anyway
    order = sorted(groups, key=lambda g: -sum(it.size for it in g.items))
    chunk = max(1, min(64, len(order) // (jobs * 8)))
    results = []
    with ProcessPoolExecutor(max_workers=min(jobs, len(order)), mp_context=ctx,
                             initializer=_init, initargs=(settings_list, inline, _STATE["rc"])) as ex:
        for part in ex.map(run_group, order, chunksize=chunk):
            results.extend(part)
    return results


def default_jobs() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:   # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)
