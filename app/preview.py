"""The 3D preview of uploaded models: ``build(files, mesh) -> bytes`` (``POST /preview``).

It runs in a pool worker (app/api/pool.py), like ``app.api.work.validate``, and reads the same inputs
(name, data, forced kind). Each file is read with the project's reader (``schemas.reader``), every
md5anim is paired with an uploaded md5mesh exactly as the pipeline pairs it (``app.pairing.pair``,
no disk), and the poses and skinned vertices come from the project's skinning
(``rules._shared.skinning``: ``engine_local_poses`` + ``model_poses`` + ``skin_vertices``), in the
ENGINE's frame: the frame the bounds are in and that MD604 tests (docs/engine.md §5.3, §5.5). The
browser draws what it is given and skins nothing itself.

Nothing is stored. A file that cannot be previewed (unreadable, another MD5Version layout, a broken
skeleton...) gets an entry with ``notes`` that say why; the preview of the others is unaffected.

Payload format ("MD5P", version 1; all numbers little-endian)
-------------------------------------------------------------
::

    bytes 0..3    b"MD5P"
    bytes 4..7    uint32 format version (1)
    bytes 8..11   uint32 H: length of the JSON header
    bytes 12..    the header, UTF-8 JSON (H bytes), then zero padding to a multiple of 8
    then          the binary section: the arrays, each starting at a multiple of 8

An array in the header is ``{"offset": O, "count": N, "dtype": D, "shape": [...]}``: N elements of
type D (``f4`` float32, ``i4`` int32, ``u1`` uint8) at byte O *from the start of the payload*
(so ``new Float32Array(buffer, O, N)`` reads it), row-major in ``shape``. Non-finite values stay
NaN/±inf in the binary section; the JSON header never holds one (a missing number is ``null``).

The header::

    {"format": "md5lint-preview", "version": 1, "budget_bytes": ..., "tolerance": 1.0,
     "files": [entry, ...],                  # one per uploaded file, in upload order
     "notes": [...]}

Every entry has ``path``, ``kind`` (as the reader decided it), ``preview`` (``"mesh"``, ``"anim"``
or ``"none"``: nothing drawable, e.g. a .md5camera or .def) and ``notes`` (why something is missing).

A md5mesh entry (``"preview": "mesh"``)::

    joints: {count, names, parents (i4 J), positions (f4 J×3, model space)} | null
    geometry: null, or {vertex_count, tri_count, weight_count,
        positions (f4 V×3: the bind pose, every submesh's vertices one after the other),
        flags (u1 V: 1 = every weight usable, as the project's skinning takes it; 2 = partly
               (drawn from its usable weights only); 0 = none usable: NaN position),
        tris (i4 T×3, each submesh's own vertex indices, as written; -1 where unreadable),
        vert_weight_start, vert_weight_count (i4 V, as written), weight_joint (i4 W),
        submeshes: [{index, shader, first_vertex, vertex_count, first_tri, tri_count,
                     first_weight, weight_count}],
        box: [minx, miny, minz, maxx, maxy, maxz] of the bind pose}

A md5anim entry (``"preview": "anim"``)::

    mesh_file (index of the entry of its mesh, or null), paired_mesh, pairing (as in the report),
    frame_count, frame_rate,
    joints: {count, names, parents (i4), flags (i4), starts (i4)} | null,
    bounds: f4 B×6 (minx miny minz maxx maxy maxz per frame, as written) | null,
    poses: null (then ``notes`` says why), or {
        frames: i4 K (the frame numbers included, ascending), subsampled (bool),
        joints: f4 K×J×3 (model-space joint positions, engine frame),
        skeleton: "mesh" or "anim" (whose parent list composed the joints),
        vertices: f4 K×V×3 (the skinned mesh, same vertex order as the mesh's geometry) | null,
        excess: f4 E (per frame, E = min(frames, bounds): how far the skinned mesh reaches beyond
                 that frame's bounds on its worst side, negative when inside, over the vertices
                 MD604 takes (flags 1); exact above the tolerance, as the rule computes it) | null,
        offending: [{frame, excess, side}] the frames beyond the tolerance, worst first (≤ 200),
        offending_count}

The bytes of all arrays stay within ``BYTE_BUDGET``: the mesh geometry first (omitted, with a
note, when it alone is larger), then the animated frames, the budget shared by the anims; an anim
whose frames do not all fit gets an even subsample (always the first and last frame) that keeps the
frames whose bounds do not contain the skinned mesh, the worst first (what MD604 names), up to half
of the frames included. The skinning work is capped too
(``MAX_VERTEX_FRAMES`` skinned positions per anim).
"""
from __future__ import annotations

import json
import struct

import numpy as np

MAGIC = b"MD5P"
VERSION = 1
BYTE_BUDGET = 32 * 1024 * 1024
MAX_VERTEX_FRAMES = 2_500_000     # skinned positions computed per anim
MAX_VERTICES = 2_000_000          # a mesh with more gets no geometry
MAX_JOINTS = 10_000               # a skeleton with more is not previewed
MAX_OFFENDING = 200
TOLERANCE = 1.0                   # MD604's default (the engine's r_checkBounds epsilon)
SKIN_BATCH = 2_000_000            # weights × frames skinned at once
_I4 = np.iinfo(np.int32)


class _Buffers:
    """The binary section: arrays appended at 8-byte aligned offsets."""

    def __init__(self):
        self.parts: list[bytes] = []
        self.size = 0

    def add(self, arr, dtype: str, shape=None) -> dict:
        np_type = {"f4": "<f4", "i4": "<i4", "u1": "u1"}[dtype]
        if dtype == "i4":
            arr = np.clip(np.asarray(arr, np.float64 if np.asarray(arr).dtype.kind == "f" else np.int64),
                          _I4.min, _I4.max)
        a = np.ascontiguousarray(arr, dtype=np_type)
        data = a.tobytes()
        ref = {"offset": self.size, "count": int(a.size), "dtype": dtype,
               "shape": [int(s) for s in (shape if shape is not None else a.shape)]}
        pad = (-len(data)) % 8
        self.parts.append(data + b"\0" * pad)
        self.size += len(data) + pad
        return ref


def _num(x) -> float | None:
    x = float(x)
    return x if np.isfinite(x) else None


def _ints(block, field: str) -> np.ndarray:
    return block.ints(field)


def _valid_parents(parents: np.ndarray) -> bool:
    n = parents.size
    return n > 0 and parents[0] < 0 and bool((parents[1:] < np.arange(1, n)).all())


def _clean_parents(parents: np.ndarray) -> np.ndarray:
    p = np.asarray(parents, np.int64).copy()
    p[p < 0] = -1            # the loader stores any negative parent as none (rules/pair joint_lists)
    return p


# ------------------------------------------------------------------------------------------ mesh
class _MeshData:
    """What the anims of a mesh need: its display skin and vertex layout."""

    def __init__(self, doc, skin, vmap, nverts, full):
        self.doc, self.skin, self.vmap, self.nverts, self.full = doc, skin, vmap, nverts, full


def _display_skin(doc):
    """A ``skinning.MeshSkin`` of every vertex that has a usable weight (its usable weights only,
    in file order), the map vertex -> skin row (-1: none usable) and the per-vertex flags.

    A vertex whose weight range and joints are all valid keeps exactly the weights the project's
    ``skinning.mesh_skin`` takes (the same order), so its positions are those of MD604; a broken
    vertex is drawn from what is usable, and flagged."""
    from rules._shared import skinning

    jb = doc.joints
    nj = len(jb) if jb is not None else 0
    joints, biases, offsets, counts, flags = [], [], [], [], []
    for m in doc.meshes:
        v, w = m.verts, m.weights
        nv, nw = len(v), len(w)
        if not nv:
            continue
        start, count = _ints(v, "start"), _ints(v, "count")
        s = np.clip(start, 0, nw)
        e = np.maximum(np.clip(start + count, 0, nw), s)
        n = e - s
        if nw:
            wj = _ints(w, "joint")
            good_w = (wj >= 0) & (wj < nj) & np.isfinite(w.cols("bias", "x", "y", "z")).all(axis=1)
        else:
            wj = np.zeros(0, np.int64)
            good_w = np.zeros(0, bool)
        total = int(n.sum())
        idx = np.arange(total) - np.repeat(np.cumsum(n) - n, n) + np.repeat(s, n)
        vid = np.repeat(np.arange(nv), n)
        keep = good_w[idx] if total else np.zeros(0, bool)
        idx, vid = idx[keep], vid[keep]
        usable = np.bincount(vid, minlength=nv)
        full = (count >= 1) & (start >= 0) & (start + count <= nw) & (usable == count)
        flags.append(np.where(full, 1, np.where(usable > 0, 2, 0)).astype(np.uint8))
        if idx.size:
            joints.append(wj[idx])
            biases.append(w.col("bias")[idx])
            offsets.append(w.cols("x", "y", "z")[idx])
        counts.append(usable)
    if not counts:
        return None, np.zeros(0, np.int64), np.zeros(0, np.uint8)
    count = np.concatenate(counts)
    flag = np.concatenate(flags)
    has = count > 0
    vmap = np.full(count.size, -1, np.int64)
    vmap[has] = np.arange(int(has.sum()))
    if not has.any() or nj == 0:
        return None, np.full(count.size, -1, np.int64), np.zeros(count.size, np.uint8)
    c = count[has]
    skin = skinning.MeshSkin(parents=_clean_parents(_ints(jb, "parent")), joint=np.concatenate(joints),
                             bias=np.concatenate(biases), offset=np.concatenate(offsets),
                             vptr=np.concatenate(([0], np.cumsum(c))), bind=np.zeros((c.size, 3)))
    return skin, vmap, flag


def _mesh_entry(doc, out: _Buffers, budget: list[int], notes: list[str]):
    from rules._shared import skinning

    entry: dict = {"joints": None, "geometry": None}
    jb = doc.joints
    if jb is not None and len(jb):
        if len(jb) > MAX_JOINTS:
            notes.append(f"{len(jb):,} joints: more than the preview draws ({MAX_JOINTS:,})")
        else:
            pos = jb.cols("x", "y", "z")
            entry["joints"] = {"count": len(jb), "names": list(jb.names),
                               "parents": out.add(_clean_parents(_ints(jb, "parent")), "i4"),
                               "positions": out.add(pos, "f4")}
    else:
        notes.append("no joints were read")
    nverts = sum(len(m.verts) for m in doc.meshes)
    ntris = sum(len(m.tris) for m in doc.meshes)
    nweights = sum(len(m.weights) for m in doc.meshes)
    cost = nverts * (12 + 1 + 8) + ntris * 12 + nweights * 4
    bare = _MeshData(doc, None, np.zeros(0, np.int64), 0, np.zeros(0, bool))
    if not nverts:
        notes.append("no vertices were read")
        return entry, bare
    if nverts > MAX_VERTICES or cost > budget[0]:
        notes.append(f"the mesh is too large to preview ({nverts:,} vertices, {ntris:,} triangles)")
        return entry, bare
    skin, vmap, flag = _display_skin(doc)
    bind = np.full((nverts, 3), np.nan)
    if skin is not None and entry["joints"] is not None:
        jr = skinning.quat_matrix(jb.cols("qx", "qy", "qz"))
        jt = jb.cols("x", "y", "z")
        rows = np.flatnonzero(vmap >= 0)
        bind[rows] = skinning.skin_vertices(skin, jr[None], jt[None], np.zeros(rows.size, np.int64),
                                            vmap[rows])
    else:
        flag = np.zeros(nverts, np.uint8)
        notes.append("no vertex could be placed (no usable weights or joints)")
    subs, tris, wstart, wcount, wjoint = [], [], [], [], []
    fv = ft = fw = 0
    for m in doc.meshes:
        nv, nt, nw = len(m.verts), len(m.tris), len(m.weights)
        subs.append({"index": m.index, "shader": m.shader.value if m.shader is not None else None,
                     "first_vertex": fv, "vertex_count": nv, "first_tri": ft, "tri_count": nt,
                     "first_weight": fw, "weight_count": nw})
        if nt:
            t = np.stack([m.tris.col(c) for c in ("v0", "v1", "v2")], axis=1)
            with np.errstate(invalid="ignore"):
                tris.append(np.where(np.isfinite(t), np.trunc(np.nan_to_num(t)), -1))
        if nv:
            wstart.append(_ints(m.verts, "start"))
            wcount.append(_ints(m.verts, "count"))
        if nw:
            wjoint.append(_ints(m.weights, "joint"))
        fv, ft, fw = fv + nv, ft + nt, fw + nw
    empty = np.zeros(0)
    finite = np.isfinite(bind).all(axis=1)
    box = ([_num(x) for x in bind[finite].min(axis=0)] + [_num(x) for x in bind[finite].max(axis=0)]
           if finite.any() else None)
    entry["geometry"] = {
        "vertex_count": nverts, "tri_count": ntris, "weight_count": nweights,
        "positions": out.add(bind, "f4"), "flags": out.add(flag, "u1"),
        "tris": out.add(np.concatenate(tris) if tris else np.zeros((0, 3)), "i4", (ntris, 3)),
        "vert_weight_start": out.add(np.concatenate(wstart) if wstart else empty, "i4"),
        "vert_weight_count": out.add(np.concatenate(wcount) if wcount else empty, "i4"),
        "weight_joint": out.add(np.concatenate(wjoint) if wjoint else empty, "i4"),
        "submeshes": subs, "box": box}
    budget[0] -= cost
    return entry, _MeshData(doc, skin, vmap, nverts, flag == 1)


# ------------------------------------------------------------------------------------------ anim
def _runs(frames: np.ndarray, batch: int):
    """Contiguous runs [a, b) of the sorted frame numbers, at most ``batch`` long."""
    if not frames.size:
        return
    a = prev = int(frames[0])
    for f in frames[1:].tolist():
        if f != prev + 1 or f - a >= batch:
            yield a, prev + 1
            a = f
        prev = f
    yield a, prev + 1


def _poses(pose, parents, frames: np.ndarray, batch: int):
    """(r, t) of the given frames (engine frame), in batches: yields (frame numbers, r, t)."""
    from rules._shared import skinning

    flags, starts, base, mat = pose
    for a, b in _runs(frames, batch):
        # one frame more: the engine reads the frames as one flat array (an overrun reads the next)
        local = skinning.engine_local_poses(flags, starts, base, mat[a:b + 1])[: b - a]
        r, t = skinning.model_poses(local, parents)
        yield np.arange(a, b), r, t


def _excess(pos: np.ndarray, bounds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per frame of ``pos`` (K, V, 3) against ``bounds`` (K, 6): worst excess and its side index."""
    from rules._shared.skinning import _excess_of  # noqa: PLC2701 - the rule's own comparison

    k, v = pos.shape[:2]
    if not v:
        return np.full(k, -np.inf), np.zeros(k, np.int64)
    ex = _excess_of(pos.reshape(-1, 3), np.repeat(bounds[:, 0:3], v, axis=0),
                    np.repeat(bounds[:, 3:6], v, axis=0)).reshape(k, v, 6)
    with np.errstate(invalid="ignore"):
        ex = np.where(np.isnan(ex), -np.inf, ex).max(axis=1)
    return ex.max(axis=1), ex.argmax(axis=1)


def _choose_frames(nf: int, k: int, offending: np.ndarray) -> np.ndarray:
    """``k`` of ``nf`` frames: the offending ones (worst first, at most half of ``k``, at least the
    worst), then the first and last, then evenly spaced ones."""
    if k >= nf:
        return np.arange(nf)
    k = max(k, 1)
    first = list(dict.fromkeys([*offending[: max(1, k // 2)].tolist(), 0, nf - 1]))[:k]
    rest = k - len(first)
    even = np.linspace(0, nf - 1, rest + 2).round().astype(np.int64)[1:-1].tolist() if rest > 0 else []
    keep = list(dict.fromkeys([*first, *even]))
    for f in range(nf):             # rounding made two the same: any other frame
        if len(keep) >= k:
            break
        if f not in keep:
            keep.append(f)
    return np.array(sorted(keep[:k]), np.int64)


def _anim_entry(doc, mesh: _MeshData | None, out: _Buffers, budget: int, notes: list[str]) -> dict:
    from rules._shared import skinning

    h = doc.hierarchy
    nf = len(doc.frames) if doc.frames is not None else 0
    rate = doc.frame_rate.int_value if doc.frame_rate is not None else None
    entry: dict = {"frame_count": nf, "frame_rate": rate, "joints": None, "bounds": None, "poses": None}
    if h is not None and len(h):
        if len(h) > MAX_JOINTS:
            notes.append(f"{len(h):,} joints: more than the preview draws ({MAX_JOINTS:,})")
            return entry
        entry["joints"] = {"count": len(h), "names": list(h.names), "parents": out.add(_ints(h, "parent"), "i4"),
                           "flags": out.add(_ints(h, "flags"), "i4"), "starts": out.add(_ints(h, "start"), "i4")}
    bounds = doc.bounds.values if doc.bounds is not None and len(doc.bounds) else None
    if bounds is not None:
        entry["bounds"] = out.add(bounds, "f4")
    if h is None or not len(h):
        notes.append("no hierarchy was read: nothing to pose")
        return entry
    chosen = _skeleton(_clean_parents(_ints(h, "parent")), mesh, notes)
    if chosen is None:
        return entry
    parents, skeleton = chosen
    pose = skinning.pose_arrays(doc, parents)
    if pose is None:
        notes.append("the frames cannot be posed (missing blocks, or frames of unequal length)")
        return entry
    entry["poses"] = _anim_poses(pose, parents, skeleton, mesh, bounds, out, budget, notes)
    return entry


def _skeleton(anim_parents: np.ndarray, mesh: _MeshData | None, notes: list[str]):
    """(parents, "mesh" or "anim"): the parent list the joints are composed with (the mesh's, when
    the anim is posed on one); None, with a note, when it cannot be posed."""
    if mesh is None:
        if not _valid_parents(anim_parents):
            notes.append("the anim's hierarchy is broken (a root that is not first, or a parent after "
                         "its child): no pose")
            return None
        return anim_parents, "anim"
    mdoc = mesh.doc
    mp = _clean_parents(_ints(mdoc.joints, "parent")) if mdoc.joints is not None else np.zeros(0, np.int64)
    if mp.size != anim_parents.size:
        notes.append(f"the anim has {anim_parents.size} joints and its mesh {mp.size}: it cannot be "
                     "posed on the mesh")
        return None
    if (mp != anim_parents).any():
        notes.append("the anim's parents differ from its mesh's: it cannot be posed on the mesh")
        return None
    if not _valid_parents(mp):
        notes.append("the mesh's hierarchy is broken (a root that is not first, or a parent after "
                     "its child): no pose")
        return None
    return mp, "mesh"


def _frames_that_fit(nf: int, nj: int, mesh: _MeshData | None, budget: int, notes: list[str]):
    """(k, skin, nv): how many of the ``nf`` frames fit in ``budget`` (and the skinning cap), with
    the mesh's skin and vertex count, or without them (skeleton only, with a note) when not even
    one frame of skinned vertices fits; None, with a note, when not even the skeleton fits."""
    skin = mesh.skin if mesh is not None else None
    nv = mesh.nverts if skin is not None else 0
    per_frame = nj * 12 + nv * 12
    k = min(nf, budget // max(per_frame, 1))
    if nv:
        k = min(k, MAX_VERTEX_FRAMES // nv)
    if k < 1:
        if nv:       # drop the vertices rather than everything
            skin, nv, per_frame = None, 0, nj * 12
            k = min(nf, budget // per_frame)
            notes.append("the skinned mesh is too large to animate in the preview: skeleton only")
        if k < 1:
            notes.append("the anim is too large to preview")
            return None
    return k, skin, nv


def _rule_excess(mesh: _MeshData, pose, parents, bounds: np.ndarray):
    """(excess, side) per frame with bounds, by the rule's own exact, fast test; (None, None) when
    the rule has no skin of the mesh."""
    from rules._shared import skinning

    rule_skin = skinning.mesh_skin(mesh.doc)
    if rule_skin is None:
        return None, None
    tree = skinning.build_tree(rule_skin)
    ex6 = skinning.frame_bounds_excess(tree, pose, parents, bounds, TOLERANCE)
    with np.errstate(invalid="ignore"):
        ex6 = np.where(np.isnan(ex6), -np.inf, ex6)
    return ex6.max(axis=1), ex6.argmax(axis=1)


def _worst_first(excess: np.ndarray) -> np.ndarray:
    """The frames whose excess is beyond the tolerance, worst first."""
    offending = np.flatnonzero(excess > TOLERANCE)
    return offending[np.argsort(-excess[offending], kind="stable")]


def _anim_poses(pose, parents, skeleton: str, mesh: _MeshData | None, bounds, out: _Buffers, budget: int,
                notes: list[str]) -> dict | None:
    """The entry's ``poses`` (the frames that fit, posed and skinned, with their excess over the
    bounds); None, with a note, when not even one frame fits."""
    from rules._shared import skinning

    nf = pose[3].shape[0]
    fit = _frames_that_fit(nf, parents.size, mesh, budget, notes)
    if fit is None:
        return None
    k, skin, nv = fit
    excess = side = None
    nb = min(nf, bounds.shape[0]) if bounds is not None else 0
    if skin is not None and nb and k < nf:
        # not every frame fits: find the offending ones with the rule's own exact, fast test
        excess, side = _rule_excess(mesh, pose, parents, bounds)
    offending = _worst_first(excess) if excess is not None else np.zeros(0, np.int64)
    frames = _choose_frames(nf, k, offending)
    measure = nb if excess is None else 0
    joints, verts, full_ex, full_side = _posed_frames(pose, parents, frames, mesh, skin, nv, bounds, measure)
    if excess is None and skin is not None and nb:
        # every frame is included: the excess of the skinned positions themselves (the rule's test)
        excess = np.full(nb, -np.inf)
        side = np.zeros(nb, np.int64)
        inb = frames < nb
        excess[frames[inb]], side[frames[inb]] = full_ex[inb], full_side[inb]
        offending = _worst_first(excess)
    poses = {"frames": out.add(frames, "i4"), "subsampled": bool(frames.size < nf), "skeleton": skeleton,
             "joints": out.add(joints, "f4"), "vertices": out.add(verts, "f4") if verts is not None else None,
             "excess": out.add(excess, "f4") if excess is not None else None,
             "offending": [{"frame": int(f), "excess": _num(excess[f]), "side": skinning.SIDES[int(side[f])]}
                           for f in offending[:MAX_OFFENDING]],
             "offending_count": int(offending.size)}
    if frames.size < nf:
        notes.append(f"{frames.size:,} of {nf:,} frames included (the payload budget)")
    return poses


def _posed_frames(pose, parents, frames: np.ndarray, mesh: _MeshData | None, skin, nv: int, bounds, nb: int):
    """(joints K×J×3, vertices K×V×3 or None, excess K, side K) of the given frames, in batches;
    the excess (of the vertices MD604 takes) is measured for the frames below ``nb`` only."""
    from rules._shared import skinning

    joints = np.empty((frames.size, parents.size, 3), np.float32)
    verts = np.empty((frames.size, nv, 3), np.float32) if nv else None
    full_ex = np.full(frames.size, -np.inf)
    full_side = np.zeros(frames.size, np.int64)
    rows = np.flatnonzero(mesh.vmap >= 0) if nv else None
    full_rows = np.flatnonzero(mesh.full) if nv else None
    wpv = max(1, int(skin.vptr[-1]) // max(skin.nverts, 1)) if skin is not None else 1
    batch = max(1, min(256, SKIN_BATCH // max(nv * wpv, 1)))
    at = 0
    for fnums, r, t in _poses(pose, parents, frames, batch):
        n = fnums.size
        joints[at:at + n] = t
        if nv:
            vi = mesh.vmap[rows]
            p = skinning.skin_vertices(skin, r, t, np.repeat(np.arange(n), vi.size), np.tile(vi, n))
            block = np.full((n, nv, 3), np.nan)
            block[:, rows] = p.reshape(n, vi.size, 3)
            verts[at:at + n] = block
            if nb:
                inb = fnums < nb
                if inb.any():
                    e, s = _excess(block[inb][:, full_rows], bounds[fnums[inb]])
                    full_ex[at:at + n][inb], full_side[at:at + n][inb] = e, s
        at += n
    return joints, verts, full_ex, full_side


# ------------------------------------------------------------------------------------------ build
def _read(name: str, data, kind):
    from app.api.work import load
    from schemas.reader import kind_of, read

    raw = load(data)
    return read(raw, kind_of(name, raw[:65536], kind))


def build(files: list[tuple[str, "bytes | object", str | None]], mesh: str | None = None) -> bytes:
    """The preview payload (see the module docstring) of ``files`` (name, data, forced kind);
    ``mesh`` names the uploaded md5mesh every anim is posed on, else pairing is automatic.

    Never raises for what is in the files (only ``MemoryError``, which the pool turns into its
    memory budget): each file's part is guarded on its own, and anything unexpected beyond that
    gives a payload with a note and no drawings."""
    names = [(name, kind) for name, _, kind in files]
    try:
        return _build(files, mesh)
    except MemoryError:
        raise
    except Exception as e:        # a bug of ours: the report is unaffected, the preview says so
        header = {"format": "md5lint-preview", "version": VERSION, "budget_bytes": BYTE_BUDGET,
                  "tolerance": TOLERANCE, "notes": [f"the preview failed ({type(e).__name__})"],
                  "files": [{"path": n, "kind": k or "unknown", "preview": "none", "notes": []} for n, k in names]}
        return _pack(header, _Buffers())


def _build(files, mesh):
    out = _Buffers()
    header: dict = {"format": "md5lint-preview", "version": VERSION, "budget_bytes": BYTE_BUDGET,
                    "tolerance": TOLERANCE, "files": [], "notes": []}
    entries, docs = _read_all(files)
    del files
    paired = _pairings(entries, docs, mesh, header["notes"])
    budget = [BYTE_BUDGET]
    meshes = _mesh_entries(entries, docs, out, budget)
    _anim_entries(entries, docs, paired, meshes, out, budget)
    for entry, doc in zip(entries, docs):
        if doc is not None and doc.kind not in ("md5mesh", "md5anim"):
            entry["notes"].append(f"nothing to draw (a {doc.kind} file)")
    header["files"] = entries
    return _pack(header, out)


def _read_all(files) -> tuple[list[dict], list]:
    """(an entry per file, its Document or None): a file that cannot be read only gets a note."""
    docs = []
    entries = []
    for name, data, kind in files:
        entry: dict = {"path": name, "kind": kind or "unknown", "preview": "none", "notes": []}
        try:
            doc = _read(name, data, kind)
            entry["kind"] = doc.kind
        except MemoryError:
            raise
        except Exception as e:       # never a 500: this file is just not previewed
            doc = None
            entry["notes"].append(f"the file could not be read ({type(e).__name__})")
        docs.append(doc)
        entries.append(entry)
    return entries, docs


def _pairings(entries: list[dict], docs: list, mesh: str | None, notes: list[str]) -> dict:
    """Each anim's pairing (by file index) as the pipeline pairs it, without the disk; none, with a
    note, if pairing fails."""
    from app.pairing import Checked, pair
    from schemas.document import UnknownDocument
    from schemas.source import SourceMap

    try:
        placeholder = UnknownDocument(source=SourceMap(b""))
        pairings = pair([Checked(e["path"], d if d is not None else placeholder) for e, d in zip(entries, docs)],
                        mesh, None)
        return pairings.anims
    except MemoryError:
        raise
    except Exception as e:
        notes.append(f"pairing failed ({type(e).__name__}): anims are shown without their mesh")
        return {}


def _mesh_entries(entries: list[dict], docs: list, out: _Buffers, budget: list[int]) -> dict[int, _MeshData]:
    """Fill in the entry of every md5mesh (within ``budget``); file index -> what its anims need."""
    from schemas.document import MeshDocument

    meshes: dict[int, _MeshData] = {}
    for i, (entry, doc) in enumerate(zip(entries, docs)):
        if not isinstance(doc, MeshDocument):
            continue
        if doc.variant is not None:
            entry["notes"].append(f"an MD5Version {doc.variant} layout: not previewed")
            continue
        try:
            got, md = _mesh_entry(doc, out, budget, entry["notes"])
            entry.update(got)
            entry["preview"] = "mesh"
            meshes[i] = md
        except MemoryError:
            raise
        except Exception as e:
            entry["notes"].append(f"the mesh could not be previewed ({type(e).__name__})")
    return meshes


def _anim_entries(entries: list[dict], docs: list, paired: dict, meshes: dict[int, _MeshData], out: _Buffers,
                  budget: list[int]) -> None:
    """Fill in the entry of every md5anim, posed on its mesh's preview when it has one; the anims
    share what the meshes left of ``budget``."""
    from schemas.document import AnimDocument

    anims = [i for i, d in enumerate(docs) if isinstance(d, AnimDocument)]
    share = budget[0] // max(len(anims), 1)
    for i in anims:
        entry, doc = entries[i], docs[i]
        p = paired.get(i)
        mesh_index = next((k for k, e in enumerate(entries) if p is not None and docs[k] is p.mesh), None)
        entry.update({"mesh_file": mesh_index if mesh_index in meshes else None,
                      "paired_mesh": p.mesh_path if p is not None else None,
                      "pairing": p.how if p is not None else None})
        if doc.variant is not None:
            entry["notes"].append(f"an MD5Version {doc.variant} layout: not previewed")
            continue
        md = meshes.get(mesh_index) if mesh_index is not None else None
        if p is not None and md is None:
            entry["notes"].append("its mesh has no preview: the skeleton is posed with the anim's own parents")
        try:
            before = out.size
            entry.update(_anim_entry(doc, md, out, share, entry["notes"]))
            entry["preview"] = "anim"
            budget[0] -= out.size - before
        except MemoryError:
            raise
        except Exception as e:
            entry["notes"].append(f"the anim could not be previewed ({type(e).__name__})")


def _pack(header: dict, out: _Buffers) -> bytes:
    """The payload bytes: magic, version, header length, the header (array offsets made absolute),
    padding, the arrays."""
    head = json.dumps(header, ensure_ascii=False, separators=(",", ":"), allow_nan=False).encode()
    start = 12 + len(head)
    pad = (-start) % 8
    base = start + pad
    _rebase(header, base)
    head = json.dumps(header, ensure_ascii=False, separators=(",", ":"), allow_nan=False).encode()
    # the offsets grew by ``base`` digits: lay out again until the header length is stable
    while True:
        start = 12 + len(head)
        new_base = start + (-start) % 8
        if new_base == base:
            break
        _rebase(header, new_base - base)
        base = new_base
        head = json.dumps(header, ensure_ascii=False, separators=(",", ":"), allow_nan=False).encode()
    return b"".join([MAGIC, struct.pack("<II", VERSION, len(head)), head, b"\0" * (base - 12 - len(head)),
                     *out.parts])


def _rebase(obj, delta: int) -> None:
    """Add ``delta`` to every array reference's offset."""
    if isinstance(obj, dict):
        if "offset" in obj and "dtype" in obj and "count" in obj:
            obj["offset"] += delta
            return
        for v in obj.values():
            _rebase(v, delta)
    elif isinstance(obj, list):
        for v in obj:
            _rebase(v, delta)


def parse(payload: bytes) -> dict:
    """The JSON header of a payload (for tests and tools; ``array`` reads an array it references)."""
    if payload[:4] != MAGIC:
        raise ValueError("not an md5lint preview payload")
    version, n = struct.unpack_from("<II", payload, 4)
    if version != VERSION:
        raise ValueError(f"preview payload version {version}, expected {VERSION}")
    return json.loads(payload[12:12 + n])


def array(payload: bytes, ref: dict | None) -> np.ndarray | None:
    """The numpy array a header reference points at."""
    if ref is None:
        return None
    dt = {"f4": "<f4", "i4": "<i4", "u1": "u1"}[ref["dtype"]]
    a = np.frombuffer(payload, dtype=dt, count=ref["count"], offset=ref["offset"])
    return a.reshape(ref["shape"]) if ref["shape"] else a
