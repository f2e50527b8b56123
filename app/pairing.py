"""Pair every checked md5anim with the md5mesh it animates, and run the cross-file rules.

Which mesh an anim is checked against, in this order (the first that applies wins; the anim's
report says which mesh and how, in ``paired_mesh`` and ``pairing``):

1. ``explicit``: the mesh named by the caller (CLI ``--mesh MESH ANIM...``, REST ``mesh`` field).
2. ``def``: a Doom 3 ``.def`` ``model`` decl lists the anim (``anim <alias> <path>``) and its
   ``mesh``. The .def files are those among the checked files and, only when the inputs were read
   from disk, ``*.def`` files in the inputs' folders, their ancestors and the ancestors' ``def/``
   folders. Decl paths are relative to the game base directory and resolved as the engine does
   (engine-behaviour.md §6.3): '\\' is '/', case-insensitive, matched as a path suffix against the
   checked files, and (disk only) looked up under each ancestor of the .def file's folder.
3. ``folder``: the anim's folder holds exactly one checked md5mesh.
4. ``prefix``: of several meshes in the anim's folder, the one whose file name shares the longest
   prefix with the anim's, where the prefix must be the whole mesh name or end at a '_', '-' or '.'
   in it (``zfat`` + ``zfat_walk1``, ``level0_body`` + ``level0_run``). A tie pairs nothing.

Otherwise the anim is not paired (``paired_mesh`` stays None) and no cross-file rule runs.

Each checked ``.def`` file gets its own report (kind "def") with the .def rules' findings. Unresolved
decl paths are reported as missing only when the disk could be searched (never in the REST service,
which must not read the disk).
"""
from __future__ import annotations

import glob
import os

from rules.context import LintContext
from rules.engine import ResolvedConfig, run_rules
from schemas.defs import DefDocument, normalise, read_def
from schemas.document import AnimDocument, MeshDocument
from schemas.report import FileReport

MAX_DEF_FILES = 64
MAX_DEF_BYTES = 8 << 20
MAX_ANCESTORS = 6
_SEPARATORS = "_-."


def _is_def(path: str) -> bool:
    return path.lower().endswith(".def")


def _norm(path: str) -> str:
    return normalise(os.path.normpath(path)) if path else ""


def inputs_on_disk(checked) -> bool:
    """True when every input is a real file of the same size (CLI inputs), so the disk may be
    searched for .def files and referenced meshes. The REST service should pass ``disk=False``."""
    if not checked:
        return False
    for c in checked:
        try:
            if not os.path.isfile(c.file.path) or os.path.getsize(c.file.path) != len(c.file.data):
                return False
        except (OSError, ValueError):
            return False
    return True


def _ancestors(path: str, levels: int = MAX_ANCESTORS) -> list[str]:
    d = os.path.dirname(os.path.abspath(path))
    out = []
    for _ in range(levels + 1):
        out.append(d)
        parent = os.path.dirname(d)
        if parent == d:
            break
        d = parent
    return out


def _discover_defs(checked, known: set[str]) -> list[str]:
    found: list[str] = []
    seen = set(known)
    dirs: list[str] = []
    for c in checked:
        for d in _ancestors(c.file.path):
            if d not in dirs:
                dirs.append(d)
    for d in dirs:
        for pattern in (os.path.join(d, "*.def"), os.path.join(d, "def", "*.def")):
            for p in sorted(glob.glob(pattern)):
                rp = os.path.realpath(p)
                if rp in seen:
                    continue
                seen.add(rp)
                found.append(p)
                if len(found) >= MAX_DEF_FILES:
                    return found
    return found


def _find_ci(base: str, rel: str) -> str | None:
    """``base/rel`` on disk, matching each component case-insensitively."""
    cur = base
    for part in [p for p in rel.replace("\\", "/").split("/") if p and p != "."]:
        cand = os.path.join(cur, part)
        if os.path.exists(cand):
            cur = cand
            continue
        try:
            names = os.listdir(cur)
        except OSError:
            return None
        low = part.lower()
        hit = next((n for n in sorted(names) if n.lower() == low), None)
        if hit is None:
            return None
        cur = os.path.join(cur, hit)
    return cur if os.path.isfile(cur) else None


class _Resolver:
    def __init__(self, checked, disk: bool):
        self.disk = disk
        self.files = [(c, _norm(c.file.path)) for c in checked]

    def checked(self, ref_path: str, kind: str):
        """The checked file a decl path names: the longest match of trailing path components. One
        path must be a component suffix of the other; without disk access (uploads, whose names
        carry no game directory) matching file names are enough."""
        want = [p for p in normalise(ref_path).split("/") if p]
        best, best_len = None, 0
        for c, n in self.files:
            if c.doc.kind != kind or not want:
                continue
            have = [p for p in n.split("/") if p]
            k = 0
            while k < min(len(want), len(have)) and want[-1 - k] == have[-1 - k]:
                k += 1
            if k == 0 or not (k == len(want) or k == len(have) or not self.disk):
                continue
            if k > best_len:
                best, best_len = c, k
        return best

    def on_disk(self, ref_path: str, def_path: str) -> str | None:
        if not self.disk or not def_path:
            return None
        for base in _ancestors(def_path):
            hit = _find_ci(base, ref_path)
            if hit is not None:
                return hit
        return None

    def resolve(self, ref, kind: str, def_path: str):
        c = self.checked(ref.path, kind)
        if c is not None:
            ref.resolved = c.file.path
        else:
            ref.resolved = self.on_disk(ref.path, def_path)
        ref.searched = self.disk
        return c


def _read_disk(path: str, kind: str, cache: dict):
    if path in cache:
        return cache[path]
    doc = None
    try:
        with open(path, "rb") as fh:
            data = fh.read()
        from schemas.reader import read
        doc = read(data, kind)
    except OSError:
        doc = None
    cache[path] = doc
    return doc


def _stem(path: str) -> str:
    base = os.path.basename(path.replace("\\", "/"))
    return os.path.splitext(base)[0].lower()


def _prefix_score(mesh_stem: str, anim_stem: str) -> int:
    """Length of the common prefix when it is the whole mesh name, or cut back to just after a
    separator of the mesh name ("level0_" of "level0_body"); 0 when there is none."""
    n = 0
    for a, b in zip(mesh_stem, anim_stem):
        if a != b:
            break
        n += 1
    if n == len(mesh_stem):
        return n
    for k in range(n, 0, -1):
        if mesh_stem[k - 1] in _SEPARATORS:
            return k
    return 0


def _match_explicit(explicit: str, meshes):
    cands = [explicit, os.path.normpath(explicit)]
    for c in meshes:
        if c.file.path in cands or os.path.normpath(c.file.path) in cands:
            return c
    try:
        real = os.path.realpath(explicit)
        for c in meshes:
            if os.path.realpath(c.file.path) == real:
                return c
    except (OSError, ValueError):
        pass
    base = os.path.basename(explicit.replace("\\", "/"))
    hits = [c for c in meshes if os.path.basename(c.file.path.replace("\\", "/")) == base]
    return hits[0] if len(hits) == 1 else None


def apply(checked: list, rc: ResolvedConfig, explicit_mesh: str | None = None, *,
          disk: bool | None = None) -> None:
    """Set ``paired_mesh``/``pairing`` on every anim report and append the pair rules' findings;
    read the .def files among ``checked`` and give each its own report with the .def rules."""
    if disk is None:
        disk = inputs_on_disk(checked)
    # .def files among the inputs: read them as decls
    defs: list[tuple[DefDocument, str, object]] = []
    for c in checked:
        if _is_def(c.file.path) or getattr(c.doc, "kind", None) == "def":
            doc = c.doc if isinstance(c.doc, DefDocument) else read_def(c.file.data)
            c.doc = doc
            c.report = FileReport(path=c.file.path, kind="def", diagnostics=[])
            defs.append((doc, c.file.path, c))
    if disk:
        known = {os.path.realpath(c.file.path) for c in checked}
        for p in _discover_defs([c for c in checked if not _is_def(c.file.path)], known):
            try:
                if os.path.getsize(p) > MAX_DEF_BYTES:
                    continue
                with open(p, "rb") as fh:
                    defs.append((read_def(fh.read()), p, None))
            except OSError:
                continue
    meshes = [c for c in checked if isinstance(c.doc, MeshDocument)]
    anims = [c for c in checked if isinstance(c.doc, AnimDocument)]
    resolver = _Resolver(checked, disk)
    disk_docs: dict = {}

    # decls: anim file -> (mesh checked-or-path) in decl order
    by_def: dict[int, tuple[object, str]] = {}
    for doc, def_path, _ in defs:
        for m in doc.models:
            mesh_c = resolver.resolve(m.mesh, "md5mesh", def_path) if m.mesh is not None else None
            mesh_ref = m.mesh
            for a in m.anims:
                for ref in a.paths:
                    anim_c = resolver.resolve(ref, "md5anim", def_path)
                    if anim_c is None or id(anim_c) in by_def or mesh_ref is None or mesh_ref.resolved is None:
                        continue
                    if mesh_c is not None:
                        by_def[id(anim_c)] = (mesh_c.doc, mesh_c.file.path)
                    else:
                        mdoc = _read_disk(mesh_ref.resolved, "md5mesh", disk_docs)
                        if isinstance(mdoc, MeshDocument):
                            by_def[id(anim_c)] = (mdoc, mesh_ref.resolved)

    explicit = None
    if explicit_mesh:
        hit = _match_explicit(explicit_mesh, meshes)
        if hit is not None:
            explicit = (hit.doc, hit.file.path)
        elif disk and os.path.isfile(explicit_mesh):
            mdoc = _read_disk(explicit_mesh, "md5mesh", disk_docs)
            if isinstance(mdoc, MeshDocument):
                explicit = (mdoc, explicit_mesh)

    folders: dict[str, list] = {}
    for c in meshes:
        folders.setdefault(os.path.dirname(_norm(c.file.path)), []).append(c)

    for c in anims:
        pick, how = None, None
        if explicit is not None:
            pick, how = explicit, "explicit"
        elif id(c) in by_def:
            pick, how = by_def[id(c)], "def"
        else:
            here = folders.get(os.path.dirname(_norm(c.file.path)), [])
            if len(here) == 1:
                pick, how = (here[0].doc, here[0].file.path), "folder"
            elif len(here) > 1:
                stem = _stem(c.file.path)
                scored = sorted(((_prefix_score(_stem(m.file.path), stem), i) for i, m in enumerate(here)),
                                reverse=True)
                if scored[0][0] > 0 and (len(scored) == 1 or scored[1][0] < scored[0][0]):
                    m = here[scored[0][1]]
                    pick, how = (m.doc, m.file.path), "prefix"
        if pick is None:
            continue
        mdoc, mpath = pick
        c.report.paired_mesh = mpath
        c.report.pairing = how
        ctx = LintContext(c.doc, mesh=mdoc, mesh_path=mpath)
        c.report.diagnostics.extend(run_rules(ctx, rc, "pair"))

    for doc, _, c in defs:
        if c is not None:
            c.report.diagnostics.extend(run_rules(LintContext(doc), rc, "def"))
