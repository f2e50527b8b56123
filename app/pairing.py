"""Pair every checked md5anim with the md5mesh it animates (the pipeline's pair step).

Which mesh an anim is checked against, in this order (the first that applies wins; the anim's
report says which mesh and how, in ``paired_mesh`` and ``pairing``):

1. ``explicit``: the mesh named by the caller (CLI ``--mesh MESH ANIM...``, REST ``mesh`` field).
2. ``def``: a Doom 3 ``.def`` ``model`` decl lists the anim (``anim <alias> <path>``) and its
   ``mesh``. The .def files are those among the checked files and, only when the disk may be read,
   ``*.def`` files in the inputs' folders, their ancestors and the ancestors' ``def/`` folders.
   Decl paths are relative to the game base directory and resolved as the engine does
   (docs/engine.md §6.3): '\\' is '/', case-insensitive, matched as a path suffix against the
   checked files, and (disk only) looked up under each ancestor of the .def file's folder.
3. ``folder``: the anim's folder holds exactly one checked md5mesh.
4. ``prefix``: of several meshes in the anim's folder, the one whose file name shares the longest
   prefix with the anim's, where the prefix must be the whole mesh name or end at a '_', '-' or '.'
   in it (``zfat`` + ``zfat_walk1``, ``level0_body`` + ``level0_run``). A tie pairs nothing.

Otherwise the anim is not paired and no cross-file rule runs. ``pair()`` only decides: it returns
the pairings and, for each checked .def file, the decl paths that were looked up and not found
(what the .def rules report); the pipeline runs the rules. Documents are never modified.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

from app.disk import Disk, ancestors, find_ci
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
    how: str                 # explicit, def, folder or prefix


@dataclass
class Pairings:
    anims: dict[int, Pairing] = field(default_factory=dict)         # input index -> its mesh
    missing: dict[int, frozenset[int]] = field(default_factory=dict)  # .def input index -> ref offsets not found


def _norm(path: str) -> str:
    return normalise(os.path.normpath(path)) if path else ""


def _components(path: str) -> list[str]:
    return [p for p in path.split("/") if p]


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
        for base in ancestors(def_path):
            hit = find_ci(base, ref_path)
            if hit is not None:
                return hit
        return None


@dataclass
class _Decls:
    """What the .def decls say: anim index -> its mesh, and each .def input's unresolved refs."""

    anims: dict[int, Pairing] = field(default_factory=dict)
    missing: dict[int, set[int]] = field(default_factory=dict)


def _read_decls(defs, resolver: _Resolver, checked: list[Checked]) -> _Decls:
    out = _Decls()
    for def_index, doc, def_path in defs:
        missing = out.missing.setdefault(def_index, set()) if def_index is not None else set()

        def find(ref: DefRef, kind: str):
            hit = resolver.checked(ref.path, kind)
            where = None if hit is not None else resolver.on_disk(ref.path, def_path)
            if hit is None and where is None and resolver.disk is not None:
                missing.add(ref.start)
            return hit, where

        for m in doc.models:
            mesh = find(m.mesh, "md5mesh") if m.mesh is not None else (None, None)
            for a in m.anims:
                for ref in a.paths:
                    anim_i, _ = find(ref, "md5anim")
                    if anim_i is None or anim_i in out.anims:
                        continue
                    got = _decl_mesh(mesh, checked, resolver.disk)
                    if got is not None:
                        out.anims[anim_i] = got
    return out


def _decl_mesh(mesh, checked: list[Checked], disk: Disk | None) -> Pairing | None:
    mesh_i, mesh_at = mesh
    if mesh_i is not None:
        return Pairing(checked[mesh_i].doc, checked[mesh_i].path, "def")
    doc = disk.document(mesh_at, "md5mesh") if disk is not None and mesh_at else None
    return Pairing(doc, mesh_at, "def") if isinstance(doc, MeshDocument) else None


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
    if disk is not None and os.path.isfile(explicit):
        doc = disk.document(explicit, "md5mesh")
        if isinstance(doc, MeshDocument):
            return Pairing(doc, explicit, "explicit")
    return None


def _by_folder(anim_path: str, here: list[int], checked: list[Checked]) -> Pairing | None:
    if len(here) == 1:
        m = checked[here[0]]
        return Pairing(m.doc, m.path, "folder")
    if len(here) > 1:
        stem = _stem(anim_path)
        scored = sorted(((_prefix_score(_stem(checked[i].path), stem), k) for k, i in enumerate(here)),
                        reverse=True)
        if scored[0][0] > 0 and (len(scored) == 1 or scored[1][0] < scored[0][0]):
            m = checked[here[scored[0][1]]]
            return Pairing(m.doc, m.path, "prefix")
    return None


def _def_sources(checked: list[Checked], disk: Disk | None):
    """(input index or None, DefDocument, path) of every .def: the inputs, then (disk) those near them."""
    defs = [(i, c.doc, c.path) for i, c in enumerate(checked) if isinstance(c.doc, DefDocument)]
    if disk is not None:
        known = {os.path.realpath(c.path) for c in checked}
        near = disk.defs_near([c.path for c in checked if not isinstance(c.doc, DefDocument)], known)
        defs.extend((None, doc, p) for p, doc in near)
    return defs


def pair(checked: list[Checked], explicit_mesh: str | None = None, disk: Disk | None = None) -> Pairings:
    """Decide the mesh of every checked anim (see the module docstring)."""
    meshes = [i for i, c in enumerate(checked) if isinstance(c.doc, MeshDocument)]
    decls = _read_decls(_def_sources(checked, disk), _Resolver(checked, disk), checked)
    explicit = _explicit(explicit_mesh, checked, meshes, disk)
    folders: dict[str, list[int]] = {}
    for i in meshes:
        folders.setdefault(os.path.dirname(_norm(checked[i].path)), []).append(i)
    out = Pairings(missing={i: frozenset(s) for i, s in decls.missing.items()})
    for i, c in enumerate(checked):
        if not isinstance(c.doc, AnimDocument):
            continue
        if explicit is not None:
            got = explicit
        elif i in decls.anims:
            got = decls.anims[i]
        else:
            got = _by_folder(c.path, folders.get(os.path.dirname(_norm(c.path)), []), checked)
        if got is not None:
            out.anims[i] = got
    return out
