"""Dropping verts, tris and weights from one mesh of an md5mesh, as byte edits.

``drop_records`` deletes the records' lines and renumbers what follows: the record numbers after
``vert``/``tri``/``weight``, each kept vert's first weight and weight count, each kept tri's
corners, and the mesh's ``numverts``/``numtris``/``numweights``. Kept records are otherwise
untouched (their bytes stay as written). It gives up (None) when a record to delete does not sit
alone on its line, or when a kept tri would lose a corner: the caller then offers no fix.
"""
from __future__ import annotations

import re

import numpy as np

from rules._shared.fixes import integer, line_of, replace_scalar, replace_token
from rules.base import Edit
from schemas.blocks import engine_ints
from schemas.lexer import locate_token


_PLAIN = re.compile(rb"[\sA-Za-z0-9_.+()]*")       # numbers, keywords and parens only
_TOKEN = re.compile(rb"[()]|[^\s()]+")


def _alone(data: bytes, block, i: int) -> tuple[int, int] | None:
    """The line of record i when the record is the only thing on it (a trailing // comment aside)."""
    off = int(block.offsets[i])
    s, e = line_of(data, off)
    if data[s:off].strip():
        return None
    want = len(block.LAYOUT.grammar)
    line = data[off:e].split(b"//", 1)[0]
    if _PLAIN.fullmatch(line.replace(b"-", b"")) and b"- " not in line and b"-\t" not in line:
        # the common case, without the lexer: the line holds plain tokens, as many as a record has
        return (s, e) if len(_TOKEN.findall(line)) == want else None
    _, last = locate_token(data, off, want - 1)
    rest = data[last:e].strip()
    if rest and not rest.startswith(b"//"):
        return None
    return s, e


def _new_positions(n: int, drop: np.ndarray) -> np.ndarray:
    """Old position -> new position (-1 for dropped)."""
    keep = np.ones(n, bool)
    keep[drop] = False
    new = np.cumsum(keep) - 1
    return np.where(keep, new, -1)


def _block_edits(data: bytes, block, drop: np.ndarray, edits: list[Edit]) -> bool:
    """Delete the dropped records' lines and renumber the kept records' numbers."""
    for i in drop.tolist():
        line = _alone(data, block, i)
        if line is None:
            return False
        edits.append(Edit(line[0], line[1], b""))
    new = _new_positions(len(block), drop)
    idx = block.ints("index")
    for i in np.flatnonzero((new >= 0) & (idx != new)).tolist():
        edits.append(replace_token(data, block.offsets[i], block.TOKENS["index"], integer(new[i])))
    return True


def drop_records(data: bytes, mesh, *, verts=(), tris=(), weights=()) -> list[Edit] | None:
    """Edits that remove the given records (row numbers) of ``mesh`` (see the module docstring)."""
    v_drop = np.unique(np.asarray(list(verts), np.int64))
    t_drop = np.unique(np.asarray(list(tris), np.int64))
    w_drop = np.unique(np.asarray(list(weights), np.int64))
    edits: list[Edit] = []
    for block, drop in ((mesh.verts, v_drop), (mesh.tris, t_drop), (mesh.weights, w_drop)):
        if drop.size and not _block_edits(data, block, drop, edits):
            return None
    if w_drop.size and not _renumber_ranges(data, mesh, v_drop, w_drop, edits):
        return None
    if v_drop.size and not _remap_corners(data, mesh, v_drop, t_drop, edits):
        return None
    for count, block, drop in ((mesh.num_verts, mesh.verts, v_drop), (mesh.num_tris, mesh.tris, t_drop),
                               (mesh.num_weights, mesh.weights, w_drop)):
        if drop.size:
            if count is None:
                return None
            edits.append(replace_scalar(count, integer(len(block) - drop.size)))
    return edits


def _renumber_ranges(data: bytes, mesh, v_drop, w_drop, edits: list[Edit]) -> bool:
    """Each kept vert's first weight and weight count after the weights are dropped."""
    v = mesh.verts
    start, count = v.ints("start"), v.ints("count")
    gone = np.zeros(len(mesh.weights) + 1, np.int64)
    gone[1:] = np.cumsum(np.isin(np.arange(len(mesh.weights)), w_drop))
    keep = np.ones(len(v), bool)
    keep[v_drop] = False
    for i in np.flatnonzero(keep).tolist():
        s, c = int(start[i]), int(count[i])
        if s < 0 or s + c > len(mesh.weights) or c < 1:
            return False
        ns, nc = s - int(gone[s]), c - int(gone[s + c] - gone[s])
        if nc < 1:
            return False                      # a kept vert would lose all its weights
        if ns != s:
            edits.append(replace_token(data, v.offsets[i], v.TOKENS["start"], integer(ns)))
        if nc != c:
            edits.append(replace_token(data, v.offsets[i], v.TOKENS["count"], integer(nc)))
    return True


def _remap_corners(data: bytes, mesh, v_drop, t_drop, edits: list[Edit]) -> bool:
    """Each kept tri's corners after the verts are dropped."""
    t = mesh.tris
    new = _new_positions(len(mesh.verts), v_drop)
    keep = np.ones(len(t), bool)
    keep[t_drop] = False
    corners = engine_ints(t.cols("v0", "v1", "v2"))
    for i in np.flatnonzero(keep).tolist():
        for k, field in enumerate(("v0", "v1", "v2")):
            c = int(corners[i, k])
            if not 0 <= c < len(new) or new[c] < 0:
                return False
            if new[c] != c:
                edits.append(replace_token(data, t.offsets[i], t.TOKENS[field], integer(new[c])))
    return True


def orphans(mesh, drop_tris) -> tuple[np.ndarray, np.ndarray]:
    """(verts no kept tri uses any more, weights no kept vert uses) once ``drop_tris`` are gone;
    verts that no tri used before are not counted (they are unused-vertex's)."""
    t = mesh.tris
    nv, nw = len(mesh.verts), len(mesh.weights)
    c = engine_ints(t.cols("v0", "v1", "v2"))
    ok = ((c >= 0) & (c < nv)).all(axis=1) & np.isfinite(t.cols("v0", "v1", "v2")).all(axis=1)
    keep = np.ones(len(t), bool)
    keep[np.asarray(list(drop_tris), np.int64)] = False
    before = np.bincount(c[ok].ravel(), minlength=nv)[:nv] > 0
    after = np.bincount(c[ok & keep].ravel(), minlength=nv)[:nv] > 0
    verts = np.flatnonzero(before & ~after)
    return verts, unused_weights_after(mesh, verts)


def unused_weights_after(mesh, drop_verts) -> np.ndarray:
    """Weights that only ``drop_verts`` use (no other vert's range covers them)."""
    v = mesh.verts
    nw = len(mesh.weights)
    if not len(drop_verts) or not nw:
        return np.zeros(0, np.int64)
    start, count = v.ints("start"), v.ints("count")

    def covered(rows):
        lo = np.clip(start[rows], 0, nw)
        hi = np.clip(start[rows] + np.maximum(count[rows], 0), 0, nw)
        diff = np.bincount(lo, minlength=nw + 1) - np.bincount(hi, minlength=nw + 1)
        return np.cumsum(diff[:nw]) > 0

    kept = np.setdiff1d(np.arange(len(v)), drop_verts)
    return np.flatnonzero(covered(np.asarray(drop_verts)) & ~covered(kept))
