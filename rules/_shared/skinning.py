"""Skinning an md5mesh with an md5anim's poses, exactly as docs/engine.md §5 describes, and a
fast exact test of the anim's per-frame bounds against the skinned mesh.

Pose (§5.3): the baseframe, with each animated joint's components taken from
``frame[firstComponent ...]`` in flag-bit order (Tx=1, Ty=2, Tz=4, Qx=8, Qy=16, Qz=32; unset bits are
skipped), then w recomputed from the mixed x, y, z. The engine's w = +sqrt(|1 - x² - y² - z²|) with
its conjugate (row-vector) convention is the Hamilton quaternion (x, y, z, -sqrt(|1 - x² - y² - z²|))
(§5.2); its matrix is built with the standard unnormalised formula, as idQuat::ToMat3 does, so
non-unit quaternions skew exactly as in the engine. Joints are composed parent-relative into model
space down the **mesh's** parent list (§5.1).

Vertex (§5.4): sum over its weights of bias · (t_joint + R_joint · offset), without normalisation.

Root translation (§5.3, §5.5), the engine's frame: ``idMD5Anim::LoadAnim`` subtracts the root's
baseframe translation ``baseFrame[0].t`` from every frame's animated root translation components and
then zeroes ``baseFrame[0].t``, so in the engine joint 0's translation in frame f is the file's value
minus ``baseFrame[0].t`` on every axis (``engine_local_poses``). The bounds are used as written
(``GetBounds`` subtracts the remaining root offset and ``idAnimBlend::AddBounds`` adds it back), so
what the engine needs is: the mesh skinned with the engine's pose lies inside ``bounds[f]``. When
the root's baseframe translation is zero (id's Maya exporter moves joint 0 to the origin) this is
the same as skinning the file's values as written.

Speed: ``bounds_excess`` is exact but does not skin every vertex in every frame. Vertices are put
in a Morton-ordered implicit tree (leaves of 8, fan-out 8). Each node stores, per joint used by its
vertices, the box of the 4-vectors h = (Σ bias·offset, Σ bias) of that joint's weights — a vertex
is Σ_j M_j · h_j with M_j = [R_j | t_j], linear in h — so a node's extent along an axis in a frame
is bounded by Σ_j (M_j·centre ± |M_j|·radius). Per frame batch the tree is descended breadth
first, keeping only (frame, node, side) triples whose bound could exceed the frame's bounds by more
than the tolerance; the vertices of the leaves that remain are skinned exactly. The result equals
``bounds_excess_naive`` (which skins everything) wherever the excess is above the tolerance.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LEAF = 8
FANOUT = 8
BATCH = 256           # frames per batch (bounded memory)
_REL_EPS = 1e-9       # rounding margin of the conservative bounds (relative to the magnitudes summed)


# ------------------------------------------------------------------------------------------ maths
def quat_w(xyz: np.ndarray) -> np.ndarray:
    """Hamilton w of stored x, y, z: -sqrt(|1 - x² - y² - z²|) (the engine's CalcW, conjugated)."""
    n2 = (xyz * xyz).sum(axis=-1)
    return -np.sqrt(np.abs(1.0 - n2))


def quat_matrix(xyz: np.ndarray) -> np.ndarray:
    """(..., 3) stored quaternion x, y, z -> (..., 3, 3) rotation (column-vector) matrices."""
    x, y, z = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    w = quat_w(xyz)
    m = np.empty(xyz.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - z * w)
    m[..., 0, 2] = 2 * (x * z + y * w)
    m[..., 1, 0] = 2 * (x * y + z * w)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - x * w)
    m[..., 2, 0] = 2 * (x * z - y * w)
    m[..., 2, 1] = 2 * (y * z + x * w)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def _mat_vec(r: np.ndarray, v: np.ndarray) -> np.ndarray:
    """r (..., 3, 3) @ v (..., 3), written out so every caller rounds identically."""
    return np.stack([r[..., a, 0] * v[..., 0] + r[..., a, 1] * v[..., 1] + r[..., a, 2] * v[..., 2]
                     for a in range(3)], axis=-1)


# ------------------------------------------------------------------------------------------ poses
def local_poses(flags: np.ndarray, starts: np.ndarray, baseframe: np.ndarray, frames: np.ndarray
                ) -> np.ndarray:
    """Parent-relative pose (F, J, 6) = (tx ty tz qx qy qz) of each frame (§5.3 steps 1-2).

    ``flags``/``starts`` per joint (ints), ``baseframe`` (J, 6), ``frames`` (F, C) values.
    A component index beyond the frame (a component-span error, reported elsewhere) reads on into
    the following frame as the engine does, and the baseframe value past the last frame.
    """
    nf, nc = frames.shape
    nj = baseframe.shape[0]
    pose = np.repeat(baseframe[None].astype(np.float64), nf, axis=0)
    flags = np.asarray(flags, np.int64) & 63
    starts = np.asarray(starts, np.int64)
    flat = frames.reshape(-1)
    for b in range(6):
        js = np.flatnonzero((flags >> b) & 1)
        if not js.size:
            continue
        below = flags[js] & ((1 << b) - 1)
        k = np.zeros(js.size, np.int64)
        for bb in range(b):
            k += (below >> bb) & 1
        col = starts[js] + k
        idx = np.arange(nf)[:, None] * nc + col[None, :]
        ok = (idx >= 0) & (idx < flat.size)
        vals = np.where(ok, flat[np.clip(idx, 0, max(flat.size - 1, 0))] if flat.size else 0.0,
                        pose[:, js, b])
        pose[:, js, b] = vals
    return pose[:, :nj]


def engine_local_poses(flags: np.ndarray, starts: np.ndarray, baseframe: np.ndarray, frames: np.ndarray
                       ) -> np.ndarray:
    """``local_poses`` in the engine's frame: joint 0's translation less ``baseframe[0].t`` (what
    ``idMD5Anim::LoadAnim`` does to the root at load time; see the module docstring)."""
    pose = local_poses(flags, starts, baseframe, frames)
    if pose.shape[1]:
        pose[:, 0, 0:3] -= baseframe[0, 0:3]
    return pose


def model_poses(local: np.ndarray, parents: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Compose parent-relative poses (F, J, 6) down ``parents`` -> rotations (F, J, 3, 3),
    translations (F, J, 3) in model space. A negative parent is a root (model space)."""
    rl = quat_matrix(local[..., 3:6])
    tl = local[..., 0:3]
    r = np.empty_like(rl)
    t = np.empty_like(tl)
    for j in range(local.shape[1]):
        p = int(parents[j])
        if p < 0:
            r[:, j] = rl[:, j]
            t[:, j] = tl[:, j]
        else:
            r[:, j] = np.matmul(r[:, p], rl[:, j])
            t[:, j] = t[:, p] + _mat_vec(r[:, p], tl[:, j])
    return r, t


# ------------------------------------------------------------------------------------------ mesh
@dataclass
class MeshSkin:
    """Every usable vertex of every mesh, with its weights in CSR order."""

    parents: np.ndarray     # (J,) mesh joint parents
    joint: np.ndarray       # (W,) weight joint
    bias: np.ndarray        # (W,)
    offset: np.ndarray      # (W, 3) joint-space offset
    vptr: np.ndarray        # (V+1,) vertex v's weights are [vptr[v], vptr[v+1])
    bind: np.ndarray        # (V, 3) bind-pose position (for spatial ordering)

    @property
    def nverts(self) -> int:
        return int(self.vptr.size - 1)


def mesh_skin(mesh) -> MeshSkin | None:
    """Collect the skinnable vertices of a MeshDocument. Vertices whose weight range or joints are
    out of range (errors reported by the mesh rules) are left out. None without joints."""
    jb = mesh.joints
    if jb is None or not len(jb):
        return None
    nj = len(jb)
    parents = jb.ints("parent")
    joints, biases, offsets, counts = [], [], [], []
    for m in mesh.meshes:
        v, w = m.verts, m.weights
        if not len(v) or not len(w):
            continue
        start, count = v.ints("start"), v.ints("count")
        nw = len(w)
        ok = (count >= 1) & (start >= 0) & (start + count <= nw)
        wj = w.ints("joint")
        bad_w = (wj < 0) | (wj >= nj) | ~np.isfinite(w.cols("bias", "x", "y", "z")).all(axis=1)
        if bad_w.any():
            cum = np.concatenate(([0], np.cumsum(bad_w)))
            s = np.clip(start, 0, nw)
            e = np.clip(start + count, 0, nw)
            ok &= (cum[e] - cum[s]) == 0
        start, count = start[ok], count[ok]
        if not start.size:
            continue
        total = int(count.sum())
        idx = np.arange(total) - np.repeat(np.cumsum(count) - count, count) + np.repeat(start, count)
        joints.append(wj[idx])
        biases.append(w.col("bias")[idx])
        offsets.append(w.cols("x", "y", "z")[idx])
        counts.append(count)
    if not joints:
        return None
    count = np.concatenate(counts)
    skin = MeshSkin(parents=parents, joint=np.concatenate(joints), bias=np.concatenate(biases),
                    offset=np.concatenate(offsets), vptr=np.concatenate(([0], np.cumsum(count))),
                    bind=np.zeros((count.size, 3)))
    # bind pose: the mesh joints are absolute (model space)
    jr = quat_matrix(jb.cols("qx", "qy", "qz"))
    jt = jb.cols("x", "y", "z")
    skin.bind = skin_vertices(skin, jr[None], jt[None], np.zeros(count.size, np.int64),
                              np.arange(count.size))
    return skin


def skin_vertices(skin: MeshSkin, r: np.ndarray, t: np.ndarray, fi: np.ndarray, vi: np.ndarray
                  ) -> np.ndarray:
    """Exact positions (P, 3) of vertex ``vi[p]`` in frame ``fi[p]`` of the model-space pose
    (r (F, J, 3, 3), t (F, J, 3))."""
    if not vi.size:
        return np.zeros((0, 3))
    lo, hi = skin.vptr[vi], skin.vptr[vi + 1]
    cnt = hi - lo
    seg = np.concatenate(([0], np.cumsum(cnt)[:-1]))
    widx = np.arange(int(cnt.sum())) - np.repeat(seg, cnt) + np.repeat(lo, cnt)
    wf = np.repeat(fi, cnt)
    j = skin.joint[widx]
    pos = (_mat_vec(r[wf, j], skin.offset[widx]) + t[wf, j]) * skin.bias[widx, None]
    return np.add.reduceat(pos, seg, axis=0)


# ------------------------------------------------------------------------------------------ tree
@dataclass
class _Level:
    size: int               # vertices per node (in Morton rank)
    nodes: int
    ptr: np.ndarray         # (nodes+1,) CSR into the entries
    joint: np.ndarray       # (E,) entry joint
    obar: np.ndarray        # (E, 3) representative joint-space offset ō of the joint's weights
    b: np.ndarray           # (E, 2) centre, half-extent of b = Σ bias (0 for vertices not using it)
    dc: np.ndarray          # (E, 3) centre of d = Σ bias·offset - b·ō
    dr: np.ndarray          # (E, 3) half-extent of d
    anchor: np.ndarray      # (nodes,) entry (relative to ptr) whose weight point anchors the node
    s: np.ndarray           # (nodes, 2) centre, half-extent of the vertex bias sums
    oc: np.ndarray          # (E, 3) centre of the weights' own offsets o = e / b
    orr: np.ndarray         # (E, 3) half-extent of o
    convex: np.ndarray      # (nodes,) bool: every bias > 0, so each vertex is s x a convex combination


@dataclass
class SkinTree:
    skin: MeshSkin
    order: np.ndarray       # Morton rank -> vertex
    levels: list[_Level]    # levels[0] = leaves ... levels[-1] = root
    omax: np.ndarray        # (J,) largest weight offset length per joint
    sample: np.ndarray      # vertices whose exact excess bounds the search (_sample_vertices)


def _morton(p: np.ndarray) -> np.ndarray:
    lo, hi = p.min(axis=0), p.max(axis=0)
    q = ((p - lo) / np.maximum(hi - lo, 1e-12) * 1023).astype(np.int64)
    q = np.clip(q, 0, 1023)
    code = np.zeros(p.shape[0], np.int64)
    for bit in range(10):
        for a in range(3):
            code |= ((q[:, a] >> bit) & 1) << (3 * bit + a)
    return code


def _box(values: np.ndarray, first: np.ndarray, partial: np.ndarray):
    mn = np.minimum.reduceat(values, first, axis=0)
    mx = np.maximum.reduceat(values, first, axis=0)
    mn[partial] = np.minimum(mn[partial], 0.0)
    mx[partial] = np.maximum(mx[partial], 0.0)
    return (mn + mx) / 2, (mx - mn) / 2


def build_tree(skin: MeshSkin) -> SkinTree:
    """The implicit vertex tree with its per-node, per-joint bounds (see the module docstring).

    A vertex is v = Σ_j (b_j·q̄_j + R_j·d_j) with q̄_j = t_j + R_j·ō_j, for any ō_j; with the node's
    anchor point P = q̄_a and s = Σ_j b_j this is v = s·P + Σ_j b_j·(q̄_j - P) + Σ_j R_j·d_j. Boxes of
    s, b_j and d_j over the node's vertices bound v in every pose; they are tight because ō_j is the
    node's mean offset (d small) and q̄_j - P is only the divergence of the node's weight points.
    """
    nv = skin.nverts
    nj = max(int(skin.parents.size), int(skin.joint.max()) + 1 if skin.joint.size else 1)
    finite = np.isfinite(skin.bind).all(axis=1)
    bind = np.where(finite[:, None], skin.bind, 0.0)
    order = np.argsort(_morton(bind), kind="stable")
    rank = np.empty(nv, np.int64)
    rank[order] = np.arange(nv)
    # per (vertex, joint): b = Σ bias, e = Σ bias·offset
    cnt = np.diff(skin.vptr)
    wv = np.repeat(np.arange(nv), cnt)
    key = rank[wv] * nj + skin.joint
    srt = np.argsort(key, kind="stable")
    key = key[srt]
    h = np.concatenate([skin.offset * skin.bias[:, None], skin.bias[:, None]], axis=1)[srt]
    first = np.flatnonzero(np.concatenate(([True], key[1:] != key[:-1])))
    h = np.add.reduceat(h, first, axis=0)
    key = key[first]
    prank, pj = key // nj, key % nj
    vsum = np.add.reduceat(h[:, 3], np.flatnonzero(np.concatenate(([True], prank[1:] != prank[:-1]))))
    levels: list[_Level] = []
    size = LEAF
    while True:
        nodes = -(-nv // size)
        node = prank // size
        k2 = node * nj + pj
        s2 = np.argsort(k2, kind="stable")
        k2s = k2[s2]
        f2 = np.flatnonzero(np.concatenate(([True], k2s[1:] != k2s[:-1])))
        hs = h[s2]
        users = np.diff(np.concatenate((f2, [k2s.size])))
        enode = k2s[f2] // nj
        nsize = np.minimum(size, nv - enode * size)
        partial = users < nsize        # some vertices of the node do not use the joint: b = d = 0 there
        # ō: the bias-weighted mean offset (the mean of the raw sums when the biases cancel)
        esum = np.add.reduceat(hs[:, :3], f2, axis=0)
        bsum = np.add.reduceat(hs[:, 3], f2)
        with np.errstate(invalid="ignore", divide="ignore"):
            obar = np.where(np.abs(bsum)[:, None] > 1e-12, esum / bsum[:, None], 0.0)
        obar = np.nan_to_num(obar)
        d = hs[:, :3] - hs[:, 3:4] * np.repeat(obar, users, axis=0)
        bc, br = _box(hs[:, 3:4], f2, partial)
        dc, dr = _box(d, f2, partial)
        ptr = np.searchsorted(enode, np.arange(nodes + 1))
        # anchor: the entry with the largest total bias in the node
        best = np.full(nodes, -np.inf)
        np.maximum.at(best, enode, bsum)
        is_best = bsum >= best[enode]
        anchor = np.zeros(nodes, np.int64)
        cand = np.flatnonzero(is_best)[::-1]            # first best entry wins (written last)
        anchor[enode[cand]] = cand - ptr[enode[cand]]
        with np.errstate(invalid="ignore", divide="ignore"):
            own = hs[:, :3] / hs[:, 3:4]
        own = np.where(np.isfinite(own), own, 0.0)
        oc, orr = _box(own, f2, np.zeros(f2.size, bool))
        pos_b = np.minimum.reduceat(hs[:, 3], f2) > 0
        convex = np.ones(nodes, bool)
        np.logical_and.at(convex, enode, pos_b)
        vnode = np.arange(nv) // size                   # rank -> node
        smin = np.full(nodes, np.inf)
        smax = np.full(nodes, -np.inf)
        np.minimum.at(smin, vnode, vsum)
        np.maximum.at(smax, vnode, vsum)
        convex &= (smin > 0) & np.isfinite(smin) & np.isfinite(smax)
        levels.append(_Level(size, nodes, ptr, k2s[f2] % nj, obar,
                             np.concatenate([bc, br], axis=1), dc, dr, anchor,
                             np.stack([(smin + smax) / 2, (smax - smin) / 2], axis=1),
                             oc, orr, convex))
        if nodes == 1:
            break
        size *= FANOUT
    omax = np.zeros(nj)
    np.maximum.at(omax, skin.joint, np.nan_to_num(np.linalg.norm(skin.offset, axis=1), nan=np.inf))
    return SkinTree(skin, order, levels, omax, _sample_vertices(skin))


# ------------------------------------------------------------------------------------------ bounds
SIDES = ("-x", "-y", "-z", "+x", "+y", "+z")   # excess index k: k < 3 below min on axis k, else above max


def _excess_of(pos: np.ndarray, bmin: np.ndarray, bmax: np.ndarray) -> np.ndarray:
    """(P, 6) how far each position lies outside its frame's bounds, per side."""
    return np.concatenate([bmin - pos, pos - bmax], axis=1)


def bounds_excess_naive(skin: MeshSkin, r, t, bmin, bmax) -> np.ndarray:
    """Reference: skin every vertex in every frame; (F, 6) worst excess per frame and side."""
    nf, nv = bmin.shape[0], skin.nverts
    out = np.full((nf, 6), -np.inf)
    for f in range(nf):
        pos = skin_vertices(skin, r, t, np.full(nv, f), np.arange(nv))
        out[f] = _excess_of(pos, bmin[f][None], bmax[f][None]).max(axis=0)
    return out


def _ivec(mc, mr, xc, xr):
    """Interval matrix (mc ± mr) times interval vector (xc ± xr): centre, radius."""
    return _mat_vec(mc, xc), _mat_vec(np.abs(mc), xr) + _mat_vec(mr, np.abs(xc) + xr)


def _node_bounds(lv: _Level, pose, item, pn):
    """Conservative (lo, hi) (P, 3) of the root-relative positions of node pn[p]'s vertices over
    every frame of item[p]. ``pose`` = (rc, rr, tc, tr, cc, cr): per item, the rotations and the
    root-relative translations as centre ± radius, and the root translation c (centre ± radius)."""
    rc_all, rr_all, tc_all, tr_all, cc_all, cr_all = pose
    lens = lv.ptr[pn + 1] - lv.ptr[pn]
    seg = np.concatenate(([0], np.cumsum(lens)[:-1]))
    eidx = np.arange(int(lens.sum())) - np.repeat(seg, lens) + np.repeat(lv.ptr[pn], lens)
    ei = np.repeat(item, lens)
    ej = lv.joint[eidx]
    rc, rr = rc_all[ei, ej], rr_all[ei, ej]                   # (E, 3, 3)
    tc, tr = tc_all[ei, ej], tr_all[ei, ej]                   # (E, 3)
    # weight point of ō (root-relative): q̄' = R ō + t'
    ob = lv.obar[eidx]
    qc, qr = _ivec(rc, rr, ob, np.zeros_like(ob))
    qc, qr = qc + tc, qr + tr
    pc, pr = qc[seg + lv.anchor[pn]], qr[seg + lv.anchor[pn]]   # (P, 3) anchor P'
    gc = qc - np.repeat(pc, lens, axis=0)
    gr = qr + np.repeat(pr, lens, axis=0)
    bc, br = lv.b[eidx, 0:1], lv.b[eidx, 1:2]
    dcc, dcr = _ivec(rc, rr, lv.dc[eidx], lv.dr[eidx])
    c = bc * gc + dcc
    w = np.abs(bc) * gr + br * (np.abs(gc) + gr) + dcr
    mag = np.abs(c) + w + np.abs(qc) + qr
    sc, sr = lv.s[pn, 0:1], lv.s[pn, 1:2]
    cc, cr = cc_all[item], cr_all[item]
    # s·P' + (s - 1)·c
    extra_c = sc * pc + (sc - 1.0) * cc
    extra_r = np.abs(sc) * pr + sr * (np.abs(pc) + pr) + np.abs(sc - 1.0) * cr + sr * (np.abs(cc) + cr)
    cs = np.add.reduceat(c, seg, axis=0) + extra_c
    ws = np.add.reduceat(w, seg, axis=0) + extra_r
    eps = (np.add.reduceat(mag, seg, axis=0) + np.abs(extra_c) + extra_r
           + (np.abs(sc) + sr) * (np.abs(pc) + np.abs(cc))) * _REL_EPS + 1e-12
    lo, hi = cs - ws - eps, cs + ws + eps
    # second bound where every bias is positive: v' = s x (convex combination of weight points) + (s-1) c
    conv = lv.convex[pn]
    if conv.any():
        oc, orr = lv.oc[eidx], lv.orr[eidx]
        kc, kr = _ivec(rc, rr, oc, orr)
        kc, kr = kc + tc, kr + tr
        qmax = np.maximum.reduceat(kc + kr, seg, axis=0)
        qmin = np.minimum.reduceat(kc - kr, seg, axis=0)
        s_lo, s_hi = sc - sr, sc + sr
        e2c = (sc - 1.0) * cc
        e2r = np.abs(sc - 1.0) * cr + sr * (np.abs(cc) + cr)
        ceps = (np.maximum.reduceat(np.abs(kc) + kr, seg, axis=0) * s_hi + np.abs(e2c) + e2r) * _REL_EPS + 1e-12
        chi = np.where(qmax >= 0, s_hi * qmax, s_lo * qmax) + e2c + e2r + ceps
        clo = np.where(qmin >= 0, s_lo * qmin, s_hi * qmin) + e2c - e2r - ceps
        hi = np.where(conv[:, None], np.minimum(hi, chi), hi)
        lo = np.where(conv[:, None], np.maximum(lo, clo), lo)
    return lo, hi


GROUPS = (16, 4)      # frame groups bounded together (interval poses), largest first
GROUP_SLACK = 3.0     # a group is used when its (crude) pose-spread estimate stays below this (units)


def _items(r, t, bmin, bmax, tol, omax, known):
    """Pose items: the F single frames, then every aligned group of GROUPS[k] consecutive frames as
    intervals (centre ± radius). Returns (pose tuple, limits (items, 6), first frame (items,),
    length (items,), start items (the coarsest items whose pose spread is small enough)).
    A frame's limit is where a vertex would exceed the tolerance and ``known`` (F, 6), the excess
    some vertex is known to reach (a group's limit is the least of its frames')."""
    nf = r.shape[0]
    c = t[:, 0].copy()                                       # root translation
    tp = t - c[:, None, :]
    lim = np.concatenate([-(bmin - c), bmax - c], axis=1) + tol + np.maximum(0.0, known - tol)
    rc, rr, tc, trr, cc, cr = [r], [np.zeros_like(r)], [tp], [np.zeros_like(tp)], [c], [np.zeros_like(c)]
    lims, first, length = [lim], [np.arange(nf)], [np.ones(nf, np.int64)]
    spread_ok = {}
    base = nf
    offsets = {}
    for g in GROUPS:
        starts = np.arange(0, nf, g)
        lo_hi = [(np.minimum.reduceat(x, starts, axis=0), np.maximum.reduceat(x, starts, axis=0))
                 for x in (r, tp, c)]
        (r_lo, r_hi), (t_lo, t_hi), (c_lo, c_hi) = lo_hi
        rc.append((r_lo + r_hi) / 2)
        rr.append((r_hi - r_lo) / 2)
        tc.append((t_lo + t_hi) / 2)
        trr.append((t_hi - t_lo) / 2)
        cc.append((c_lo + c_hi) / 2)
        cr.append((c_hi - c_lo) / 2)
        lims.append(np.minimum.reduceat(lim, starts, axis=0))
        first.append(starts)
        length.append(np.minimum(g, nf - starts))
        with np.errstate(invalid="ignore"):
            spread = (rr[-1].max(axis=(2, 3)) * omax[None, :] * 3 + trr[-1].max(axis=2)).max(axis=1)
        spread_ok[g] = spread <= GROUP_SLACK                 # NaN: not ok
        offsets[g] = base
        base += starts.size
    pose = tuple(np.concatenate(x) for x in (rc, rr, tc, trr, cc, cr))
    # start items: a group of the largest size that is tight enough, else smaller, else frames
    covered = np.zeros(nf, bool)
    start = []
    for g in GROUPS:
        idx = np.flatnonzero(spread_ok[g])
        fs = idx * g
        free = ~covered[fs]
        idx = idx[free]
        start.append(offsets[g] + idx)
        for k in idx.tolist():
            covered[k * g:k * g + g] = True
    start.append(np.flatnonzero(~covered))
    return pose, np.concatenate(lims), np.concatenate(first), np.concatenate(length), \
        np.concatenate(start).astype(np.int64), offsets


def bounds_excess(tree: SkinTree, r, t, bmin, bmax, tol: float, sample: np.ndarray | None = None) -> np.ndarray:
    """(F, 6) worst excess per frame and side, exact wherever it is above ``tol`` (elsewhere a
    value <= tol, or -inf). ``r``, ``t``: model-space poses of these F frames."""
    nf = bmin.shape[0]
    out = np.full((nf, 6), -np.inf)
    if not nf:
        return out
    # exact excess of a few sample vertices per frame: a node can only matter where it could beat
    # them, so when most of the mesh is outside the bounds (the worst case) the search still
    # descends only towards the vertices that decide the maximum, not to every leaf
    known = _sample_excess(tree, r, t, bmin, bmax, sample_of(tree, r, t) if sample is None else sample)
    pose, lim, first, length, item, offsets = _items(r, t, bmin, bmax, tol, tree.omax, known)
    root = len(tree.levels) - 1
    pn = np.zeros(item.size, np.int64)
    mask = np.ones((item.size, 6), bool)

    def evaluate(lv, item, pn, mask):
        lo, hi = _node_bounds(lv, pose, item, pn)
        side = np.concatenate([-lo, hi], axis=1)
        with np.errstate(invalid="ignore"):
            open_ = mask & ~(side <= lim[item])                # NaN bounds or poses stay open
        keep = open_.any(axis=1)
        return item[keep], pn[keep], open_[keep]

    def split(item, pn, mask, into):
        """Replace the open items longer than ``into`` frames by their items of ``into`` frames."""
        sel = length[item] > into
        if not sel.any():
            return item, pn, mask
        s_item, s_pn, s_mask = item[sel], pn[sel], mask[sel]
        rep = -(-length[s_item] // into)
        seg = np.concatenate(([0], np.cumsum(rep)[:-1]))
        sub_first = np.repeat(first[s_item], rep) + (np.arange(int(rep.sum())) - np.repeat(seg, rep)) * into
        sub = sub_first if into == 1 else offsets[into] + sub_first // into
        n_item, n_pn, n_mask = evaluate(tree.levels[0], sub, np.repeat(s_pn, rep), np.repeat(s_mask, rep, axis=0))
        return (np.concatenate([item[~sel], n_item]), np.concatenate([pn[~sel], n_pn]),
                np.concatenate([mask[~sel], n_mask]))

    for li in range(root, -1, -1):
        if not item.size:
            break
        lv = tree.levels[li]
        item, pn, mask = evaluate(lv, item, pn, mask)
        if li == 0:
            # items still open at a leaf: refine them to smaller groups, then to single frames
            for into in (*GROUPS[1:], 1):
                item, pn, mask = split(item, pn, mask, into)
            break
        child = tree.levels[li - 1]
        kids = pn[:, None] * FANOUT + np.arange(FANOUT)[None, :]
        ok = kids < child.nodes
        rep = ok.sum(axis=1)
        item = np.repeat(item, rep)
        mask = np.repeat(mask, rep, axis=0)
        pn = kids[ok]
    if item.size:
        # exact skinning of the vertices of the leaves still open (single frames only here; a
        # one-frame group at the end of the batch is that frame)
        item = first[item]
        size = tree.levels[0].size
        nv = tree.skin.nverts
        ranks = pn[:, None] * size + np.arange(size)[None, :]
        ok = ranks < nv
        rep = ok.sum(axis=1)
        vf = np.repeat(item, rep)
        vm = np.repeat(mask, rep, axis=0)
        vi = tree.order[ranks[ok]]
        pos = skin_vertices(tree.skin, r, t, vf, vi)
        ex = np.where(vm, _excess_of(pos, bmin[vf], bmax[vf]), -np.inf)
        np.maximum.at(out, vf, ex)
    return np.maximum(out, known)


SAMPLE_RANDOM = 16    # vertices sampled at random, besides the bind pose's extremes in 26 directions


_DIRECTIONS = np.array([(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if x or y or z],
                       float)   # a cube's faces, edges and corners


def _extremes(pos: np.ndarray) -> np.ndarray:
    """The vertices (rows of ``pos``) farthest along each of the 26 directions."""
    with np.errstate(invalid="ignore"):
        return (np.nan_to_num(pos, nan=0.0, posinf=0.0, neginf=0.0) @ _DIRECTIONS.T).argmax(axis=0)


def _sample_vertices(skin: MeshSkin) -> np.ndarray:
    """A few vertices likely to be extreme in many poses: the bind pose's extremes and a fixed
    random handful (each batch of frames adds its first frame's extremes)."""
    nv = skin.nverts
    if not nv:
        return np.zeros(0, np.int64)
    rng = np.random.default_rng(0)
    return np.unique(np.concatenate([_extremes(skin.bind), rng.integers(0, nv, min(SAMPLE_RANDOM, nv))]))


def sample_of(tree: SkinTree, r, t) -> np.ndarray:
    """The vertices whose exact excess bounds the search: the tree's sample plus the extremes of
    the first frame's skinned mesh (one frame skinned whole, so that the sample fits the anim's
    poses, not only the bind pose)."""
    nv = tree.skin.nverts
    if not nv or not r.shape[0]:
        return tree.sample
    with np.errstate(invalid="ignore", over="ignore"):
        first = skin_vertices(tree.skin, r, t, np.zeros(nv, np.int64), np.arange(nv))
    return np.union1d(tree.sample, _extremes(first))


def _sample_excess(tree: SkinTree, r, t, bmin, bmax, vs: np.ndarray) -> np.ndarray:
    """(F, 6) the worst exact excess of the vertices ``vs`` in each frame (-inf where not finite)."""
    nf = bmin.shape[0]
    if not vs.size:
        return np.full((nf, 6), -np.inf)
    with np.errstate(invalid="ignore", over="ignore"):
        vf = np.repeat(np.arange(nf), vs.size)
        vi = np.tile(vs, nf)
        ex = _excess_of(skin_vertices(tree.skin, r, t, vf, vi), bmin[vf], bmax[vf]).reshape(nf, vs.size, 6)
        best = ex.max(axis=1)
    return np.where(np.isfinite(best), best, -np.inf)


def pose_arrays(anim, parents: np.ndarray):
    """Parent-relative inputs of an AnimDocument -> (flags, starts, baseframe (J, 6), frames (F, C))
    or None when the anim cannot be posed (missing blocks or frames of unequal length)."""
    h, b, fr = anim.hierarchy, anim.baseframe, anim.frames
    if h is None or b is None or fr is None or not len(fr):
        return None
    nj = parents.size
    if len(h) != nj or len(b) != nj:
        return None
    nc = anim.num_animated_components.int_value if anim.num_animated_components is not None else None
    counts = fr.counts
    width = int(counts[0]) if counts.size else 0
    if nc is not None and nc != width:
        return None
    mat = fr.matrix(width)
    if mat is None:
        return None
    return h.ints("flags"), h.ints("start"), b.values.copy(), mat


def frame_bounds_excess(tree: SkinTree, pose, parents: np.ndarray, bounds: np.ndarray, tol: float,
                        naive: bool = False, batch: int = BATCH) -> np.ndarray:
    """(F, 6) excess for every frame (F = min(frames, bounds rows)), batched. Frames written with
    the same values and the same bounds have the same excess: each is computed once (held poses,
    and anims whose frames animate nothing, cost one frame instead of joints x frames)."""
    flags, starts, base, mat = pose
    nf = min(mat.shape[0], bounds.shape[0])
    first, back = _distinct_frames(flags, starts, mat, bounds, nf)
    out = np.full((first.size, 6), -np.inf)
    sample = None       # chosen in the first batch, used by all (skinning a whole frame per batch
    for a in range(0, first.size, batch):   # would cost vertices x frames / batch)
        b = min(first.size, a + batch)
        sel = first[a:b]
        if back is None:
            # one frame more: the engine reads frames as one flat array (an overrun reads the next frame)
            local = engine_local_poses(flags, starts, base, mat[sel[0]:sel[-1] + 2])[: b - a]
        else:
            local = engine_local_poses(flags, starts, base, mat[sel])
        r, t = model_poses(local, parents)
        bmin, bmax = bounds[sel, 0:3], bounds[sel, 3:6]
        if naive:
            out[a:b] = bounds_excess_naive(tree.skin, r, t, bmin, bmax)
        else:
            if sample is None:
                sample = sample_of(tree, r, t)
            out[a:b] = bounds_excess(tree, r, t, bmin, bmax, tol, sample)
    return out if back is None else out[back]


def _distinct_frames(flags, starts, mat: np.ndarray, bounds: np.ndarray, nf: int):
    """(the first frame of each distinct (values, bounds) row, frame -> its distinct row), or
    (every frame, None) when a joint's components run past the frame (then a pose also reads the
    next frame's values) or when the frames are nearly all distinct."""
    width = mat.shape[1]
    used = np.asarray(starts, np.int64) + np.array([bin(int(f) & 63).count("1") for f in flags], np.int64)
    if used.size and int(used.max()) > width:
        return np.arange(nf), None
    keys = np.ascontiguousarray(np.concatenate([mat[:nf], bounds[:nf]], axis=1))
    seen: dict[bytes, int] = {}
    back = np.fromiter((seen.setdefault(row.tobytes(), len(seen)) for row in keys), np.int64, nf)
    if len(seen) > nf // 2:
        return np.arange(nf), None
    first = np.full(len(seen), nf, np.int64)
    np.minimum.at(first, back, np.arange(nf))
    return first, back
