"""Pair every checked md5anim with the md5mesh it animates, and (disk only) every checked md5mesh with
the anims on disk that pair with it (the pipeline's pair step).

Which mesh an anim is checked against, in this order (the first that applies wins; the anim's
report says which mesh and how, in ``paired_mesh`` and ``pairing``):

1. ``explicit``: the mesh named by the caller (CLI ``--mesh MESH ANIM...``, REST ``mesh`` field).
2. ``config``: the first ``[tool.md5lint.pairs]`` entry of the configuration whose anim globs match
   the anim (globs and mesh paths are relative to the configuration file's folder; ``*`` also
   matches '/'; a glob without '/' matches the file name). A mesh key that matches several meshes
   picks the one in the anim's folder; when that does not decide, or nothing matches, the next
   entry (then step 3) is tried.
3. ``def``: a Doom 3 ``.def`` ``model`` decl lists the anim (``anim <alias> <path>``) and names its
   ``mesh``; the first such decl whose mesh is found wins. The .def files are those among the
   checked files and, only when the disk may be read, ``*.def`` files in the inputs' folders and the
   folders above them up to the project root (app/disk.py), and those folders' ``def/`` folders.
   Decl paths are relative to the game base directory and resolved as md5lint does (docs/engine.md
   §6.3): '\\' is '/', case-insensitive, matched as a path suffix against the checked files, and
   (disk only) looked up under the .def file's folder and the folders above it up to the project
   root; a '..' component never resolves.
4. ``folder``: the anim's folder holds exactly one md5mesh.
5. ``prefix``: of several meshes in the anim's folder, the one whose file name shares the longest
   prefix with the anim's, where the prefix must be the whole mesh name or end at a '_', '-' or '.'
   in it (``zfat`` + ``zfat_walk1``, ``level0_body`` + ``level0_run``). A tie pairs nothing.

The meshes of steps 2, 4 and 5 are the checked files and, when the disk may be read, the files on
disk too: an anim pairs the same way whether its mesh is among the inputs or not (so pre-commit,
which passes only the staged files, pairs like ``--all-files``). A mesh read from the disk is read
whole, inside the project roots (app/disk.py).

Mesh side (disk only): every checked md5mesh is checked against the anims *on disk* (not among the
inputs, which get their own reports) that pair with it by exactly the rules above: the anims in
its folder, those that .def decls list with it, and those its ``[tool.md5lint.pairs]`` entry names,
each kept when its own pairing picks this mesh. Only their header and hierarchy are read (the whole
file for the bounds check, ``disk-bounds``).

Otherwise an anim is not paired and no cross-file rule runs. ``pair()`` only decides: it returns the
pairings, the mesh side's anims, and for each checked .def file the decl paths that were looked up
and not found (what the .def rules report); the pipeline runs the rules. Documents are never modified.
"""
from __future__ import annotations

import bisect
import fnmatch
import glob
import os
from dataclasses import dataclass, field
from pathlib import Path

from app.disk import MAX_DISK_ANIMS, MAX_MODEL_BYTES, Disk, find_ci
from schemas.defs import DefDocument, DefRef, normalise
from schemas.document import AnimDocument, Document, MeshDocument

_SEPARATORS = "_-."


@dataclass(frozen=True)
class Checked:
    """One input of the pipeline: its report path and its document."""

    path: str
    doc: Document


@dataclass(frozen=True)
class Pairing:
    mesh: MeshDocument
    mesh_path: str
    how: str                 # explicit, config, def, folder or prefix


@dataclass(frozen=True)
class DiskAnim:
    """An anim on disk that pairs with a checked mesh: its path, its header + hierarchy, and how it pairs."""

    path: str
    doc: AnimDocument
    how: str                 # config, def, folder or prefix


@dataclass
class Pairings:
    anims: dict[int, Pairing] = field(default_factory=dict)         # input index -> its mesh
    missing: dict[int, frozenset[int]] = field(default_factory=dict)  # .def input index -> ref offsets not found
    meshes: dict[int, tuple[DiskAnim, ...]] = field(default_factory=dict)  # mesh input index -> anims on disk


@dataclass(frozen=True)
class _Ref:
    """A file a pairing step found: a checked input (``index``) or a file on disk (``index`` None);
    ``key`` tells them apart (the index, or the real path)."""

    index: int | None
    path: str
    key: object


class _Folder:
    """The meshes of one folder, indexed for the file-name prefix step (steps 4 and 5)."""

    def __init__(self, refs: list[_Ref]):
        self.refs = refs
        order = sorted(range(len(refs)), key=lambda k: _stem(refs[k].path))
        self.stems = [_stem(refs[k].path) for k in order]
        self.sorted_refs = [refs[k] for k in order]
        self.exact: dict[str, list[_Ref]] = {}
        for st, r in zip(self.stems, self.sorted_refs):
            self.exact.setdefault(st, []).append(r)

    def best_prefix(self, anim_path: str) -> _Ref | None:
        """The mesh with the strictly best ``_prefix_score`` against the anim's name, in
        O(len(name) * log(meshes)): going from the longest prefix of the anim's name down, a prefix
        that ends at a separator is shared by the meshes that score it, otherwise only a mesh named
        exactly that prefix scores it; the first prefix with meshes decides (one mesh: it; more: a tie)."""
        stem = _stem(anim_path)
        for k in range(len(stem), 0, -1):
            p = stem[:k]
            if stem[k - 1] in _SEPARATORS:
                lo = bisect.bisect_left(self.stems, p)
                hi = bisect.bisect_left(self.stems, p + "\U0010ffff", lo)
                found = self.sorted_refs[lo:min(hi, lo + 2)]
            else:
                found = self.exact.get(p, [])[:2]
            if found:
                return found[0] if len(found) == 1 else None
        return None


def _norm(path: str) -> str:
    return normalise(os.path.normpath(path)) if path else ""


def _components(path: str) -> list[str]:
    return [p for p in path.split("/") if p]


def shown(path: str) -> str:
    """A path found on disk as a report shows it: relative to the current folder when below it."""
    if not os.path.isabs(path):
        return os.path.normpath(path)
    try:
        rel = os.path.relpath(path)
    except ValueError:
        return path
    return path if rel.startswith("..") else rel


class _Resolver:
    """Finds the file a decl path names: among the checked files, else (disk only) on disk."""

    def __init__(self, checked: list[Checked], disk: Disk | None):
        self.disk = disk
        self.files = [(i, c, _components(_norm(c.path))) for i, c in enumerate(checked)]

    def checked(self, ref_path: str, kind: str) -> int | None:
        """The checked file a decl path names: the longest match of trailing path components. One
        path must be a component suffix of the other; without disk access (uploads, whose names
        carry no game directory) matching file names are enough."""
        want = _components(normalise(ref_path))
        best, best_len = None, 0
        for i, c, have in self.files:
            if c.doc.kind != kind or not want:
                continue
            k = 0
            while k < min(len(want), len(have)) and want[-1 - k] == have[-1 - k]:
                k += 1
            if k == 0 or not (k == len(want) or k == len(have) or self.disk is None):
                continue
            if k > best_len:
                best, best_len = i, k
        return best

    def on_disk(self, ref_path: str, def_path: str) -> str | None:
        if self.disk is None or not def_path:
            return None
        for base in self.disk.search_folders(def_path):
            hit = find_ci(base, ref_path)
            if hit is not None and self.disk.allowed(hit):
                return hit
        return None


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


def _glob_match(rel: str, pattern: str) -> bool:
    pat = pattern[2:] if pattern.startswith("./") else pattern
    if fnmatch.fnmatchcase(rel, pat):
        return True
    return "/" not in pat and fnmatch.fnmatchcase(rel.rsplit("/", 1)[-1], pat)


def _relative(path: str, root: str) -> str:
    from app.plan import relative
    return relative(path, Path(root or "."))


class _Finder:
    """The pairing decisions of one group of checked files (see the module docstring)."""

    def __init__(self, checked: list[Checked], disk: Disk | None, pairs, root: str):
        self.checked, self.disk, self.pairs, self.root = checked, disk, tuple(pairs), root
        self.meshes = [i for i, c in enumerate(checked) if isinstance(c.doc, MeshDocument)]
        self.by_real = {os.path.realpath(c.path): i for i, c in enumerate(checked)} if disk is not None else {}
        self.meshes_in: dict[str, list[int]] = {}
        for i in self.meshes:
            self.meshes_in.setdefault(os.path.dirname(_norm(checked[i].path)), []).append(i)
        self.decl_meshes: dict[object, list[_Ref]] = {}   # anim key -> meshes of the decls listing it
        self.decl_anims: dict[object, list[str]] = {}     # mesh key -> anims on disk its decls list
        self.missing: dict[int, set[int]] = {}
        # caches: one lookup per folder, glob pattern and file, however many anims ask
        self._folders: dict[tuple[str, str], _Folder] = {}
        self._loose: dict[str, list[str]] = {}
        self._globbed: dict[str, list[_Ref]] = {}
        self._usable: dict[object, bool] = {}
        self._read_decls()

    # ---- references ---------------------------------------------------------------------
    def checked_ref(self, i: int) -> _Ref:
        return _Ref(i, self.checked[i].path, i)

    def ref(self, path: str) -> _Ref:
        """A file found on disk; a checked input when it is one (same real path)."""
        real = self.disk.real(path) if self.disk is not None else path
        i = self.by_real.get(real)
        return self.checked_ref(i) if i is not None else _Ref(None, path, real)

    def usable(self, ref: _Ref) -> bool:
        if ref.index is not None:
            return True
        if ref.key not in self._usable:
            try:
                ok = os.path.getsize(ref.path) <= MAX_MODEL_BYTES and os.path.isfile(ref.path)
            except (OSError, ValueError):
                ok = False
            self._usable[ref.key] = ok
        return self._usable[ref.key]

    def mesh_doc(self, ref: _Ref) -> MeshDocument | None:
        if ref.index is not None:
            doc = self.checked[ref.index].doc
        else:
            doc = self.disk.document(ref.path, "md5mesh") if self.disk is not None else None
        return doc if isinstance(doc, MeshDocument) else None

    # ---- .def decls -----------------------------------------------------------------------
    def _def_sources(self):
        """(input index or None, DefDocument, path) of every .def: the inputs, then (disk) those near them."""
        defs = [(i, c.doc, c.path) for i, c in enumerate(self.checked) if isinstance(c.doc, DefDocument)]
        if self.disk is not None:
            known = set(self.by_real)
            near = self.disk.defs_near([c.path for c in self.checked if not isinstance(c.doc, DefDocument)], known)
            defs.extend((None, doc, p) for p, doc in near)
        return defs

    def _resolve(self, resolver: _Resolver, ref: DefRef, kind: str, def_path: str, missing: set[int]):
        hit = resolver.checked(ref.path, kind)
        if hit is not None:
            return self.checked_ref(hit)
        where = resolver.on_disk(ref.path, def_path)
        if where is None:
            if self.disk is not None:
                missing.add(ref.start)
            return None
        return self.ref(where)

    def _read_decls(self) -> None:
        resolver = _Resolver(self.checked, self.disk)
        for def_index, doc, def_path in self._def_sources():
            missing = self.missing.setdefault(def_index, set()) if def_index is not None else set()
            for m in doc.models:
                mesh = self._resolve(resolver, m.mesh, "md5mesh", def_path, missing) if m.mesh is not None else None
                for a in m.anims:
                    for r in a.paths:
                        anim = self._resolve(resolver, r, "md5anim", def_path, missing)
                        if anim is None or mesh is None:
                            continue
                        self.decl_meshes.setdefault(anim.key, []).append(mesh)
                        if anim.index is None:
                            self.decl_anims.setdefault(mesh.key, []).append(anim.path)

    # ---- the steps ------------------------------------------------------------------------
    def _config_meshes(self, pattern: str) -> list[_Ref]:
        if pattern not in self._globbed:
            out = {i: self.checked_ref(i) for i in self.meshes
                   if _glob_match(_relative(self.checked[i].path, self.root), pattern)}
            if self.disk is not None:
                pat = pattern[2:] if pattern.startswith("./") else pattern
                for p in sorted(glob.glob(os.path.join(glob.escape(self.root or "."), pat), recursive=True)):
                    if p.lower().endswith(".md5mesh") and self.disk.allowed(p):
                        r = self.ref(p)
                        out.setdefault(r.key, r)
            self._globbed[pattern] = list(out.values())
        return self._globbed[pattern]

    def by_config(self, anim_path: str) -> _Ref | None:
        if not self.pairs:
            return None
        rel = _relative(anim_path, self.root)
        folder = os.path.realpath(os.path.dirname(anim_path) or ".")
        for mesh_pattern, anim_globs in self.pairs:
            if not any(_glob_match(rel, g) for g in anim_globs):
                continue
            cands = [r for r in self._config_meshes(mesh_pattern) if self.usable(r)]
            if len(cands) > 1:
                cands = [r for r in cands if os.path.realpath(os.path.dirname(r.path) or ".") == folder]
            if len(cands) == 1:
                return cands[0]
        return None

    def by_def(self, anim_key) -> _Ref | None:
        return next((r for r in self.decl_meshes.get(anim_key, ()) if self.usable(r)), None)

    def folder(self, anim_path: str) -> _Folder:
        """The meshes in the anim's folder: the checked ones and (disk) those on disk."""
        folder = os.path.dirname(anim_path)
        key = (os.path.dirname(_norm(anim_path)), os.path.abspath(folder or ".") if self.disk is not None else "")
        if key not in self._folders:
            out = {i: self.checked_ref(i) for i in self.meshes_in.get(key[0], [])}
            if self.disk is not None:
                for p in self.disk.files(folder, ".md5mesh"):
                    if self.disk.allowed(p):
                        r = self.ref(p)
                        out.setdefault(r.key, r)
            self._folders[key] = _Folder(list(out.values()))
        return self._folders[key]

    def by_folder(self, anim_path: str) -> tuple[_Ref, str] | None:
        here = self.folder(anim_path)
        if len(here.refs) == 1:
            return here.refs[0], "folder"
        best = here.best_prefix(anim_path) if here.refs else None
        return (best, "prefix") if best is not None else None

    def mesh_for(self, anim_path: str, anim_key) -> tuple[_Ref, str] | None:
        """The mesh an anim (checked or on disk) pairs with, and how (steps 2 to 5)."""
        ref = self.by_config(anim_path)
        if ref is not None:
            return ref, "config"
        ref = self.by_def(anim_key)
        if ref is not None:
            return ref, "def"
        return self.by_folder(anim_path)

    def pairing(self, anim_path: str, anim_key) -> Pairing | None:
        got = self.mesh_for(anim_path, anim_key)
        if got is None:
            return None
        doc = self.mesh_doc(got[0])
        return Pairing(doc, shown(got[0].path) if got[0].index is None else got[0].path, got[1]) if doc else None

    # ---- the mesh side --------------------------------------------------------------------
    def _config_anims(self, mesh_path: str) -> list[str]:
        if not self.pairs:
            return []
        rel = _relative(mesh_path, self.root)
        out: list[str] = []
        for mesh_pattern, anim_globs in self.pairs:
            if _glob_match(rel, mesh_pattern):
                for g in anim_globs:
                    pat = g[2:] if g.startswith("./") else g
                    out.extend(sorted(glob.glob(os.path.join(glob.escape(self.root or "."), pat), recursive=True)))
        return out

    def loose_anims(self, folder: str) -> list[str]:
        """The anims on disk in ``folder`` that are not checked (cached per folder)."""
        key = os.path.abspath(folder or ".")
        if key not in self._loose:
            self._loose[key] = [p for p in self.disk.files(folder, ".md5anim")
                                if self.disk.real(p) not in self.by_real and self.disk.allowed(p)]
        return self._loose[key]

    def disk_anims(self, mi: int) -> tuple[DiskAnim, ...]:
        """The anims on disk (not checked) whose pairing picks checked mesh ``mi``."""
        disk, mesh_path = self.disk, self.checked[mi].path
        cands = [*self.loose_anims(os.path.dirname(mesh_path)), *self.decl_anims.get(mi, ()),
                 *self._config_anims(mesh_path)]
        seen: set[str] = set()
        out: list[DiskAnim] = []
        for p in cands:
            real = disk.real(p)
            if real in seen or real in self.by_real or not p.lower().endswith(".md5anim") or not disk.allowed(p):
                continue
            seen.add(real)
            got = self.mesh_for(p, real)
            if got is None or got[0].index != mi:
                continue
            doc = disk.anim_header(p)
            if isinstance(doc, AnimDocument):
                out.append(DiskAnim(shown(p), doc, got[1]))
                if len(out) >= MAX_DISK_ANIMS:
                    break
        return tuple(out)


def config_links(pairs, root: str, files: list[tuple[str, str]]) -> list[list[int]]:
    """For each [tool.md5lint.pairs] entry, the indices of ``files`` ((path, kind) pairs) it names
    together: the meshes its key matches and the anims its globs match (when it names both)."""
    out = []
    rels = [_relative(p, root) for p, _ in files]
    for mesh_pattern, anim_globs in pairs:
        meshes = [k for k, (_, kind) in enumerate(files) if kind == "md5mesh" and _glob_match(rels[k], mesh_pattern)]
        anims = [k for k, (_, kind) in enumerate(files)
                 if kind == "md5anim" and any(_glob_match(rels[k], g) for g in anim_globs)]
        if meshes and anims:
            out.append(meshes + anims)
    return out


def _match_explicit(explicit: str, checked: list[Checked], meshes: list[int]) -> int | None:
    cands = (explicit, os.path.normpath(explicit))
    for i in meshes:
        p = checked[i].path
        if p in cands or os.path.normpath(p) in cands:
            return i
    try:
        real = os.path.realpath(explicit)
        for i in meshes:
            if os.path.realpath(checked[i].path) == real:
                return i
    except (OSError, ValueError):
        pass
    base = os.path.basename(explicit.replace("\\", "/"))
    hits = [i for i in meshes if os.path.basename(checked[i].path.replace("\\", "/")) == base]
    return hits[0] if len(hits) == 1 else None


def _explicit(explicit: str | None, checked: list[Checked], meshes: list[int], disk: Disk | None):
    if not explicit:
        return None
    hit = _match_explicit(explicit, checked, meshes)
    if hit is not None:
        return Pairing(checked[hit].doc, checked[hit].path, "explicit")
    doc = disk.document(explicit, "md5mesh") if disk is not None else None
    return Pairing(doc, explicit, "explicit") if isinstance(doc, MeshDocument) else None


def pair(checked: list[Checked], explicit_mesh: str | None = None, disk: Disk | None = None, *,
         pairs=(), root: str = "", mesh_side: bool = True) -> Pairings:
    """Decide the mesh of every checked anim and (with ``disk`` and ``mesh_side``) the anims on disk
    of every checked mesh (see the module docstring). ``pairs``: the configuration's
    [tool.md5lint.pairs] as (mesh path or glob, (anim globs, ...)) relative to ``root``."""
    if disk is not None:
        disk.add_roots(c.path for c in checked)
    f = _Finder(checked, disk, pairs, root)
    out = Pairings(missing={i: frozenset(s) for i, s in f.missing.items()})
    explicit = _explicit(explicit_mesh, checked, f.meshes, disk)
    for i, c in enumerate(checked):
        if isinstance(c.doc, AnimDocument):
            got = explicit if explicit is not None else f.pairing(c.path, i)
            if got is not None:
                out.anims[i] = got
    if disk is not None and mesh_side:
        for i in f.meshes:
            found = f.disk_anims(i)
            if found:
                out.meshes[i] = found
    return out
