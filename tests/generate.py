"""Deterministic generator of valid id Tech 4 (Doom 3) MD5 files of any size, for tests and benchmarks.

    python -m tests.generate mesh   [--size-mb N | --joints J --meshes M --verts V --weights-per-vert K]
                                    --seed S -o x.md5mesh
    python -m tests.generate anim   [--size-mb N | --frames F] [--mesh x.md5mesh | --joints J] --seed S -o x.md5anim
    python -m tests.generate pair   [--size-mb N | counts] --seed S -o FOLDER [--name NAME] [--def]
                                    (writes NAME.md5mesh + NAME_idle.md5anim)
    python -m tests.generate camera --frames F [--cuts 5,12] --seed S -o x.md5camera
    python -m tests.generate def    --model NAME --mesh PATH [--anim ALIAS=PATH ...] -o x.def

The module is the project's own oracle: it depends on numpy only (never on md5lint's code, nor on
``../shared``). Every file it writes is valid as docs/engine.md defines it, so md5lint must report
nothing on it with default settings (mesh + anim pairs included); ``tests/schemas/test_generate.py`` checks that.

What "valid" means here (each holds by construction):

* Skeleton: joint 0 (``origin``, at 0 0 0 with the identity orientation, as id's Maya exporter
  relocates it) is the only root, parent -1; every other parent is smaller than the joint's index;
  names are unique, non-empty and quoted.
* Quaternions: unit quaternions in the Hamilton convention with w <= 0 (the engine's rebuilt
  w = +sqrt(...) in its conjugate row-vector convention is the same rotation, §5.2); only x y z are
  written, and the printed x²+y²+z² is strictly below 1.
* md5mesh: joints are absolute (model space). A weight's offset is the bind-pose vertex in its joint's
  frame, ``R_j^T (p - t_j)``. Per vertex the weights are contiguous (start/count cover all weights once,
  in order, count >= 1), use distinct joints, have biases > 0 whose printed decimals sum to exactly 1.
  Tris have 3 distinct corners in range and every vertex is used by a triangle. Element indices equal
  their positions; header counts equal the records. ``SubMesh.bind`` is the bind-pose vertex computed
  from the printed values (Σ bias·(R_j·offset + t_j)).
* md5anim: the hierarchy is the mesh's (names, parents, order). flags="mixed": only the components
  that actually differ from the baseframe get bits (a static joint has flags 0 and startIndex 0, as the
  Maya exporter writes it); flags="all": 63 and startIndex 6·i (as the Blender exporters write it).
  numAnimatedComponents = Σ popcount; spans are contiguous and do not overlap. baseframe and frames are
  parent-relative; baseframe="frame0" (default) makes the baseframe equal frame 0 exactly as printed;
  "rest" writes the mesh's rest pose instead (what Blender writes; md5lint warns baseframe-not-frame-zero).
* Bounds are in the ENGINE's frame (§5.3/§5.5): LoadAnim subtracts baseframe[0].t from the root
  translation of every frame, so the mesh that must fit inside bounds[f] is the mesh skinned with the
  frame's pose where the root's local translation has baseframe[0].t subtracted.

  - "exact": every vertex skinned in every frame from the values as printed, rounded outwards, + pad.
  - "naive": the same without the subtraction (what a naive tool writes; with a non-zero root_offset
    it is off by exactly root_offset).
  - "conservative": per frame the union over joints of t_j ± r_j, r_j = the largest |offset| of
    joint j's weights (the vertices are convex combinations since biases > 0 sum to 1); cheap.
  - "joints": the joints' extent plus a margin (no mesh needed).
* root_offset: added to the root's baseframe translation (and so to all its frame values), to test the
  engine-frame bounds rule. With the default (0 0 0) the engine frame and the naive frame coincide.
* Numbers are printed as id's Maya exporter prints them: fixed point with 10 decimals, trailing zeros
  and a bare '.' stripped, never ``-0``. Every printed value is an integer number of 1e-10 units
  (``q``), and ``q / 1e10`` in float64 is exactly what a correct parser reads back (|q| < 2**53).
  Tabs indent, ``// meshes: name`` precedes each mesh's shader (``comments``), LF or CRLF.
* Camera: numFrames >= 1, frameRate >= 1, cuts strictly ascending in 1..numFrames-2, fov in (10, 120),
  unit quaternions.
* Deterministic: the same arguments give byte-identical output (numpy ``default_rng`` streams seeded
  with ``[seed, stream]``; the skeleton depends only on (joints, seed), so ``make_anim(joints=J,
  seed=S)`` without a mesh has the skeleton of ``make_mesh(joints=J, seed=S)``).

Text is produced by a vectorised fixed-point formatter (digit arrays, masked and compressed), so a
100 MB file takes seconds. Note: weights_per_vert > 4 is valid for the engine but md5lint reports
too-many-weights (info) since BFG keeps only 4.
"""
from __future__ import annotations

import argparse
import inspect
import math
import os
import re
import sys
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

__all__ = [
    "MeshModel", "SubMesh", "AnimModel", "make_mesh", "make_anim", "make_camera", "make_def",
    "mesh_of_size", "anim_of_size", "write_pair", "parse_mesh", "engine_pose", "skin_frames",
    "format_number", "SCALE",
]

SCALE = 10 ** 10                       # 10 printed decimals: values are int64 multiples of 1e-10
_LIMIT = (2 ** 53 - 1) / SCALE          # |value| below this keeps q / SCALE exact (~900719)
_QN2_MAX = 1.0 - 1e-9                   # printed quaternion x²+y²+z² stays at most this
_CHUNK = 250_000                        # rows rendered at a time
BITS = ("Tx", "Ty", "Tz", "Qx", "Qy", "Qz")


# =========================================================================================== numbers
def _q(x) -> np.ndarray:
    """Floats -> int64 units of 1e-10 (the printed value)."""
    x = np.asarray(x, dtype=np.float64)
    if x.size and not (np.abs(x) < _LIMIT).all():
        raise ValueError(f"value out of the exactly printable range (|x| < {_LIMIT:.0f})")
    return np.rint(x * SCALE).astype(np.int64)


def _v(q) -> np.ndarray:
    """int64 units -> float64, equal to the correctly rounded parse of the printed decimal."""
    return np.asarray(q, dtype=np.int64).astype(np.float64) / SCALE


def _q_floor(x) -> np.ndarray:
    """Outward (down) rounding to a printable value, one unit of slack for the float product."""
    return np.floor(np.asarray(x, np.float64) * SCALE).astype(np.int64) - 1


def _q_ceil(x) -> np.ndarray:
    return np.ceil(np.asarray(x, np.float64) * SCALE).astype(np.int64) + 1


def format_number(q: int) -> str:
    """One printed value (Maya exporter style) of an int in 1e-10 units: '0', '-1.5', '0.7071067691'."""
    q = int(q)
    ip, fp = divmod(abs(q), SCALE)
    s = str(ip) if fp == 0 else f"{ip}.{fp:010d}".rstrip("0")
    return "-" + s if q < 0 else s


def _vec(qs) -> str:
    return "( " + " ".join(format_number(v) for v in qs) + " )"


# ------------------------------------------------------------------------------- vectorised text
# A row is a list of columns: literal bytes, or _Int / _Num / _Pick objects of n values each. Every
# column has a fixed width; it fills its slice of an (n, width) character buffer and of a "keep" mask,
# and the rendered rows are the kept characters, row after row.
_D5 = (np.arange(100_000)[:, None] // 10 ** np.arange(4, -1, -1)[None, :] % 10 + 48).astype(np.uint8)
_TZ5 = np.logical_and.accumulate(_D5[:, ::-1] == 48, axis=1).sum(axis=1)    # trailing zeros of 5 digits
_KEEP_FRAC = np.zeros((11, 11), bool)     # row = trailing zeros of the fraction: keep '.', 10 digits
for _tz in range(11):
    _KEEP_FRAC[_tz, 0] = _tz < 10
    _KEEP_FRAC[_tz, 1:11 - _tz] = True


def _digits_into(out: np.ndarray, a: np.ndarray) -> None:
    """Zero-padded ASCII digits of a >= 0 (< 2**53) into out (n, width): 5-digit groups from a table."""
    end = out.shape[1]
    f = a.astype(np.float64)
    while end > 0:
        hi = np.floor(f / 1e5)                   # exact: a < 2**53
        k = min(5, end)
        out[:, end - k:end] = np.take(_D5, (f - hi * 1e5).astype(np.int64), axis=0)[:, 5 - k:]
        f = hi
        end -= k


def _count_digits(a: np.ndarray, width: int) -> np.ndarray:
    nd = np.ones(a.size, np.int64)
    for k in range(1, width):
        nd += a >= 10 ** k
    return nd


class _Int:
    """Integers, '-' only when negative."""

    def __init__(self, v):
        self.v = np.asarray(v, np.int64).ravel()
        self.a = np.abs(self.v)
        top = int(self.a.max()) if self.v.size else 0
        self.neg = bool((self.v < 0).any())
        self.digits = len(str(top))
        self.width = self.digits + self.neg

    def fill(self, chars, keep):
        w, s = self.digits, int(self.neg)
        if s:
            chars[:, 0] = ord("-")
            keep[:, 0] = self.v < 0
        _digits_into(chars[:, s:], self.a)
        nd = _count_digits(self.a, w)
        keep[:, s:] = np.arange(w)[None, :] >= (w - nd)[:, None]


class _Num:
    """Fixed point, 10 decimals, trailing zeros and a bare '.' stripped, never '-0'; q in 1e-10 units."""

    def __init__(self, q):
        self.q = np.asarray(q, np.int64).ravel()
        a = np.abs(self.q)
        ip = np.floor(a / 1e10).astype(np.int64)
        fp = a - ip * SCALE
        under, over = fp < 0, fp >= SCALE            # float division one unit off (never in practice)
        ip, fp = ip - under + over, fp + SCALE * under - SCALE * over
        self.ip, self.fp = ip, fp
        self.digits = len(str(int(ip.max()) if ip.size else 0))
        self.width = 1 + self.digits + 11

    def fill(self, chars, keep):
        wi = self.digits
        chars[:, 0] = ord("-")
        keep[:, 0] = self.q < 0                     # q == 0 prints "0"
        _digits_into(chars[:, 1:1 + wi], self.ip)
        nd = _count_digits(self.ip, wi)
        keep[:, 1:1 + wi] = np.arange(wi)[None, :] >= (wi - nd)[:, None]
        chars[:, 1 + wi] = ord(".")
        fhi = self.fp // 100_000
        flo = self.fp - fhi * 100_000
        chars[:, 2 + wi:7 + wi] = np.take(_D5, fhi, axis=0)
        chars[:, 7 + wi:] = np.take(_D5, flo, axis=0)
        tz = np.where(flo == 0, 5 + np.take(_TZ5, fhi), np.take(_TZ5, flo))
        keep[:, 1 + wi:] = np.take(_KEEP_FRAC, tz, axis=0)


class _Pick:
    """One of a few byte strings per row."""

    def __init__(self, table: Sequence[bytes], idx):
        self.width = max(len(t) for t in table)
        self.chars = np.zeros((len(table), self.width), np.uint8)
        self.keep = np.zeros((len(table), self.width), bool)
        for i, t in enumerate(table):
            self.chars[i, :len(t)] = np.frombuffer(t, np.uint8)
            self.keep[i, :len(t)] = True
        self.idx = np.asarray(idx, np.int64).ravel()

    def fill(self, chars, keep):
        chars[:] = np.take(self.chars, self.idx, axis=0)
        keep[:] = np.take(self.keep, self.idx, axis=0)


_col_int, _col_num, _col_pick = _Int, _Num, _Pick


def _render(n: int, cols, lengths: bool = False):
    widths = [len(c) if isinstance(c, bytes) else c.width for c in cols]
    total = sum(widths)
    chars = np.empty((n, total), np.uint8)
    keep = np.empty((n, total), bool)
    x = 0
    for c, w in zip(cols, widths):
        if isinstance(c, bytes):
            chars[:, x:x + w] = np.frombuffer(c, np.uint8)
            keep[:, x:x + w] = True
        elif w:
            c.fill(chars[:, x:x + w], keep[:, x:x + w])
        x += w
    out = chars[keep].tobytes()
    return (out, keep.sum(axis=1)) if lengths else out


def _rows(n: int, make) -> bytes:
    """Render rows [0, n) chunk by chunk; make(lo, hi) gives the columns of those rows."""
    return b"".join(_render(hi - lo, make(lo, hi)) for lo in range(0, n, _CHUNK)
                    for hi in [min(n, lo + _CHUNK)])


# ====================================================================================== quaternions
# arrays (..., 4) = (x, y, z, w), Hamilton product, column vectors
def _qmul(a, b):
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def _qconj(q):
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def _qneg_w(q):
    """The same rotation with w <= 0 (the MD5 hemisphere)."""
    return np.where(q[..., 3:4] > 0, -q, q)


def _qfull(xyz):
    """Stored x y z -> (x, y, z, w) with w = -sqrt(|1 - x²-y²-z²|)."""
    xyz = np.asarray(xyz, np.float64)
    w = -np.sqrt(np.abs(1.0 - (xyz * xyz).sum(axis=-1)))
    return np.concatenate([xyz, w[..., None]], axis=-1)


def _qmat(xyz):
    """Rotation matrices (..., 3, 3) of stored x y z (w rebuilt negative)."""
    x, y, z, w = np.moveaxis(_qfull(xyz), -1, 0)
    m = np.empty(x.shape + (3, 3))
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


def _mv(m, v):
    """(..., 3, 3) @ (..., 3) written out."""
    return np.stack([m[..., a, 0] * v[..., 0] + m[..., a, 1] * v[..., 1] + m[..., a, 2] * v[..., 2]
                     for a in range(3)], axis=-1)


def _mtv(m, v):
    """(..., 3, 3)^T @ (..., 3)."""
    return np.stack([m[..., 0, a] * v[..., 0] + m[..., 1, a] * v[..., 1] + m[..., 2, a] * v[..., 2]
                     for a in range(3)], axis=-1)


def _axis_angle(axis, angle):
    h = 0.5 * np.asarray(angle, np.float64)
    axis = np.broadcast_to(axis, h.shape + (3,))
    return np.concatenate([axis * np.sin(h)[..., None], np.cos(h)[..., None]], axis=-1)


def _unit(rng, n):
    v = rng.standard_normal((n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _q_quat(xyz, moving=None) -> np.ndarray:
    """Quantise quaternion x y z so that the printed x²+y²+z² <= _QN2_MAX (strictly below 1).

    ``moving`` (bool, same shape): only those components may be shrunk (the others are copies of
    already valid baseframe values and must stay identical)."""
    xyz = np.asarray(xyz, np.float64)
    q = _q(xyz)
    for _ in range(6):
        v = _v(q)
        n2 = (v * v).sum(axis=-1)
        bad = n2 > _QN2_MAX
        if not bad.any():
            return q
        free = np.ones(v.shape, bool) if moving is None else np.asarray(moving, bool)
        fixed = np.where(free, 0.0, v)
        room = np.maximum(0.0, _QN2_MAX - (fixed * fixed).sum(axis=-1))
        mov = np.where(free, v, 0.0)
        s = np.sqrt(room / np.maximum((mov * mov).sum(axis=-1), 1e-300)) * (1 - 1e-12)
        shrunk = np.trunc(np.where(free, v * s[..., None], v) * SCALE).astype(np.int64)
        q = np.where(bad[..., None] & free, shrunk, q)
    raise AssertionError("could not quantise a quaternion")      # pragma: no cover


# ========================================================================================= skeleton
_NAMES = ["origin", "pelvis", "spine1", "spine2", "chest", "neck", "head", "jaw",
          "l_clavicle", "l_upperarm", "l_forearm", "l_hand", "r_clavicle", "r_upperarm", "r_forearm",
          "r_hand", "l_thigh", "l_calf", "l_foot", "l_toe", "r_thigh", "r_calf", "r_foot", "r_toe",
          "l_finger1", "l_finger2", "r_finger1", "r_finger2", "l_eye", "r_eye", "tongue1", "tongue2"]


def _joint_names(n: int) -> list[str]:
    return [_NAMES[i] if i < len(_NAMES) else f"joint{i}" for i in range(n)]


@dataclass
class _Skeleton:
    names: list[str]
    parents: np.ndarray      # (J,) int64
    pos_q: np.ndarray        # (J, 3) int64 absolute positions
    quat_q: np.ndarray       # (J, 3) int64 absolute orientation x y z

    @property
    def pos(self):
        return _v(self.pos_q)

    @property
    def xyz(self):
        return _v(self.quat_q)


def _make_skeleton(joints: int, seed: int) -> _Skeleton:
    if joints < 1:
        raise ValueError("joints must be >= 1")
    rng = np.random.default_rng([seed, 1])
    n = joints
    parents = np.full(n, -1, np.int64)
    pick = rng.random(n)
    anc = rng.integers(0, 1 << 30, n)
    for j in range(1, n):
        if j <= 2 or pick[j] < 0.6:
            parents[j] = j - 1
        else:
            parents[j] = 1 + anc[j] % (j - 1)        # any earlier joint but the origin
    length = rng.uniform(3.0, 12.0, n)
    direction = _unit(rng, n)
    axes = _unit(rng, n)
    angles = rng.uniform(-np.radians(100), np.radians(100), n)
    lt = direction * length[:, None]
    lq = _qneg_w(_axis_angle(axes, angles))
    if n > 1:
        lt[1] = (0.0, 0.0, rng.uniform(30.0, 45.0))  # the pelvis above the origin
    pos = np.zeros((n, 3))
    rot = np.zeros((n, 4))
    rot[0] = (0.0, 0.0, 0.0, -1.0)                  # origin: identity at 0 0 0
    for j in range(1, n):
        p = parents[j]
        rp = _qmat(rot[p, :3])
        pos[j] = pos[p] + _mv(rp, lt[j])
        rot[j] = _qneg_w(_qmul(rot[p], lq[j]))
    return _Skeleton(_joint_names(n), parents, _q(pos), _q_quat(rot[:, :3]))


# ============================================================================================= mesh
@dataclass
class SubMesh:
    shader: str
    uv: np.ndarray            # (V, 2) as printed
    start: np.ndarray         # (V,) int64
    count: np.ndarray         # (V,) int64
    tris: np.ndarray          # (T, 3) int64
    weight_joint: np.ndarray  # (W,) int64
    bias: np.ndarray          # (W,) as printed
    offset: np.ndarray        # (W, 3) as printed
    bind: np.ndarray          # (V, 3) bind-pose vertex from the printed values
    name: str = ""


@dataclass
class MeshModel:
    names: list[str]
    parents: np.ndarray       # (J,) int64
    joint_pos: np.ndarray     # (J, 3) absolute, as printed
    joint_quat: np.ndarray    # (J, 3) absolute x y z, as printed (w = -sqrt(1 - |xyz|²))
    meshes: list[SubMesh]
    data: bytes = field(repr=False, default=b"")

    @property
    def num_joints(self) -> int:
        return len(self.names)


_ISL_W, _ISL_H = 8, 8         # vertex grid of a UV island


def _island_tris(nv: int) -> np.ndarray:
    """Two triangles per grid quad of each 8x8 island, then a fan triangle for any vertex left out
    (the last, partial island). Every vertex is used, corners distinct, indices in range."""
    idx = np.arange(nv, dtype=np.int64)
    isl = _ISL_W * _ISL_H
    r, c = (idx % isl) // _ISL_W, idx % _ISL_W
    a = idx[(c < _ISL_W - 1) & (r < _ISL_H - 1) & (idx + _ISL_W + 1 < nv)]
    tris = np.empty((2 * a.size, 3), np.int64)
    # reversed winding (2, 1, 0), as the Maya exporter writes
    tris[0::2] = np.stack([a + 1, a + _ISL_W, a], axis=1)
    tris[1::2] = np.stack([a + _ISL_W + 1, a + _ISL_W, a + 1], axis=1)
    used = np.zeros(nv, bool)
    used[tris.ravel()] = True
    extra = []
    for v in np.flatnonzero(~used).tolist():
        if used[v]:
            continue
        o = [u for u in (v - 1, v - 2, v + 1, v + 2) if 0 <= u < nv][:2]
        extra.append((v, o[0], o[1]))
        used[[v, o[0], o[1]]] = True
    if extra:
        tris = np.concatenate([tris, np.array(extra, np.int64)])
    return tris


def _weight_joints(skel: _Skeleton, k: int) -> np.ndarray:
    """(J, k): for each joint, k distinct joints to skin with: itself, its ancestors, then the nearest."""
    n = len(skel.names)
    pos = skel.pos
    table = np.empty((n, k), np.int64)
    for j in range(n):
        cand = [j]
        p = int(skel.parents[j])
        while p >= 0 and len(cand) < k:
            cand.append(p)
            p = int(skel.parents[p])
        if len(cand) < k:
            d = np.linalg.norm(pos - pos[j], axis=1)
            for o in np.argsort(d, kind="stable").tolist():
                if len(cand) >= k:
                    break
                if o not in cand:
                    cand.append(o)
        table[j] = cand[:k]
    return table


def _submesh(skel: _Skeleton, rng, nv: int, kmax: int, vary: bool, shader: str, name: str,
             table: np.ndarray) -> tuple[SubMesh, dict]:
    nj = len(skel.names)
    k = table.shape[1]
    isl = _ISL_W * _ISL_H
    n_isl = -(-nv // isl)
    isl_joint = rng.integers(1, nj, n_isl) if nj > 1 else np.zeros(n_isl, np.int64)
    isl_rad = rng.uniform(1.5, 6.0, n_isl)
    isl_th = rng.uniform(0.0, 2 * np.pi, n_isl)
    isl_ph = rng.uniform(0.3, np.pi - 1.2, n_isl)
    isl_uv = rng.uniform(0.0, 0.88, (n_isl, 2))
    i = np.arange(nv)
    g = i // isl
    r, c = (i % isl) // _ISL_W, i % _ISL_W
    th = isl_th[g] + c * (0.6 / _ISL_W)
    ph = isl_ph[g] + r * (0.8 / _ISL_H)
    rad = isl_rad[g] * (1.0 + 0.05 * rng.standard_normal(nv))
    d = np.stack([np.sin(ph) * np.cos(th), np.sin(ph) * np.sin(th), np.cos(ph)], axis=1)
    prim = isl_joint[g]
    p = skel.pos[prim] + rad[:, None] * d
    uv = isl_uv[g] + np.stack([c, r], axis=1) * (0.1 / _ISL_W) + rng.uniform(0, 0.001, (nv, 2))
    uv_q = _q(np.clip(uv, 0.0, 1.0))
    count = rng.integers(1, k + 1, nv) if vary else np.full(nv, k, np.int64)
    # biases: random, the primary joint dominant, integer units summing to exactly 1 per vertex
    valid = np.arange(k)[None, :] < count[:, None]
    raw = np.where(valid, rng.uniform(0.1, 1.0, (nv, k)), 0.0)
    raw[:, 0] += 1.0
    units = np.floor(raw / raw.sum(axis=1, keepdims=True) * SCALE).astype(np.int64)
    units = np.where(valid, np.maximum(units, 1), 0)
    units[:, 0] += SCALE - units.sum(axis=1)
    start = np.concatenate([[0], np.cumsum(count)[:-1]]).astype(np.int64)
    wj = table[prim][valid]
    bias_q = units[valid]
    wv = np.repeat(i, count)
    jr = _qmat(skel.xyz)
    jt = skel.pos
    off_q = _q(_mtv(jr[wj], p[wv] - jt[wj]))
    bias, off = _v(bias_q), _v(off_q)
    contrib = (_mv(jr[wj], off) + jt[wj]) * bias[:, None]
    bind = np.add.reduceat(contrib, start, axis=0) if nv else np.zeros((0, 3))
    tris = _island_tris(nv)
    sm = SubMesh(shader=shader, uv=_v(uv_q), start=start, count=count.astype(np.int64), tris=tris,
                 weight_joint=wj, bias=bias, offset=off, bind=bind, name=name)
    return sm, {"uv_q": uv_q, "bias_q": bias_q, "off_q": off_q}


def _mesh_text(skel: _Skeleton, parts, commandline: str, comments: bool) -> bytes:
    out = [f'MD5Version 10\ncommandline "{commandline}"\n\nnumJoints {len(skel.names)}\n'
           f"numMeshes {len(parts)}\n\njoints {{\n".encode()]
    lines = []
    for j, nm in enumerate(skel.names):
        p = int(skel.parents[j])
        line = f'\t"{nm}"\t{p} {_vec(skel.pos_q[j])} {_vec(skel.quat_q[j])}'
        if comments and p >= 0:
            line += f"\t\t// {skel.names[p]}"
        lines.append(line + "\n")
    out.append("".join(lines).encode() + b"}\n\n")
    for sm, qv in parts:
        nv, nt, nw = sm.start.size, sm.tris.shape[0], sm.weight_joint.size
        head = "mesh {\n"
        if comments:
            head += f"\t// meshes: {sm.name}\n"
        head += f'\tshader "{sm.shader}"\n\n\tnumverts {nv}\n'
        out.append(head.encode())
        uv, st, ct = qv["uv_q"], sm.start, sm.count
        out.append(_rows(nv, lambda a, b: [
            b"\tvert ", _col_int(np.arange(a, b)), b" ( ", _col_num(uv[a:b, 0]), b" ", _col_num(uv[a:b, 1]),
            b" ) ", _col_int(st[a:b]), b" ", _col_int(ct[a:b]), b"\n"]))
        out.append(f"\n\tnumtris {nt}\n".encode())
        tr = sm.tris
        out.append(_rows(nt, lambda a, b: [
            b"\ttri ", _col_int(np.arange(a, b)), b" ", _col_int(tr[a:b, 0]), b" ", _col_int(tr[a:b, 1]),
            b" ", _col_int(tr[a:b, 2]), b"\n"]))
        out.append(f"\n\tnumweights {nw}\n".encode())
        wj, bq, oq = sm.weight_joint, qv["bias_q"], qv["off_q"]
        out.append(_rows(nw, lambda a, b: [
            b"\tweight ", _col_int(np.arange(a, b)), b" ", _col_int(wj[a:b]), b" ", _col_num(bq[a:b]),
            b" ( ", _col_num(oq[a:b, 0]), b" ", _col_num(oq[a:b, 1]), b" ", _col_num(oq[a:b, 2]), b" )\n"]))
        out.append(b"}\n\n")
    return b"".join(out)


def make_mesh(joints: int = 12, meshes: int = 1, verts: int = 300, weights_per_vert: int = 3,
              vary_weights: bool = True, seed: int = 0, shader_prefix: str = "models/gen",
              crlf: bool = False, comments: bool = True) -> MeshModel:
    """A valid md5mesh: ``joints`` joints, ``meshes`` meshes of ``verts`` vertices each (>= 3), each
    vertex with 1..weights_per_vert weights (exactly weights_per_vert with vary_weights=False; at most
    the joint count)."""
    if meshes < 0:
        raise ValueError("meshes must be >= 0")
    if verts < 3:
        raise ValueError("verts must be >= 3 (every vertex must belong to a triangle)")
    if weights_per_vert < 1:
        raise ValueError("weights_per_vert must be >= 1")
    skel = _make_skeleton(joints, seed)
    k = min(weights_per_vert, joints)
    table = _weight_joints(skel, k)
    rng = np.random.default_rng([seed, 3])
    parts = [_submesh(skel, rng, verts, k, vary_weights, f"{shader_prefix}/part{m}", f"part{m}", table)
             for m in range(meshes)]
    cmd = (f"tests.generate mesh joints={joints} meshes={meshes} verts={verts} "
           f"weights={weights_per_vert}{'' if vary_weights else ' fixed'} seed={seed}")
    data = _mesh_text(skel, parts, cmd, comments)
    if crlf:
        data = data.replace(b"\n", b"\r\n")
    return MeshModel(names=list(skel.names), parents=skel.parents.copy(), joint_pos=skel.pos,
                     joint_quat=skel.xyz, meshes=[p[0] for p in parts], data=data)


def _mesh_skeleton(mesh: MeshModel) -> _Skeleton:
    return _Skeleton(list(mesh.names), np.asarray(mesh.parents, np.int64), _q(mesh.joint_pos),
                     _q(mesh.joint_quat))


# ------------------------------------------------------------------------- reading a mesh back (CLI)
_JOINT_RE = re.compile(rb'"([^"]*)"\s+(-?\d+)\s*\(\s*(\S+)\s+(\S+)\s+(\S+)\s*\)\s*\(\s*(\S+)\s+(\S+)\s+(\S+)\s*\)')


def _section(text: bytes, keyword: bytes, ncols: int) -> np.ndarray:
    body = text.translate(None, b"()").replace(keyword, b" ")
    vals = np.fromstring(body, dtype=np.float64, sep=" ") if body.strip() else np.zeros(0)
    if vals.size % ncols:
        raise ValueError(f"malformed {keyword.decode()} section")
    return vals.reshape(-1, ncols)


def parse_mesh(data: bytes) -> MeshModel:
    """Read an md5mesh written in this module's layout (used by ``anim --mesh``): enough to pose and
    skin it. Values are exact (numpy's correctly rounded parser). Not a general-purpose reader."""
    text = re.sub(rb"//[^\n]*", b"", data.replace(b"\r\n", b"\n"))
    jm = re.search(rb"\njoints\s*\{(.*?)\}", text, re.S)
    if jm is None:
        raise ValueError("no joints block")
    rows = _JOINT_RE.findall(jm.group(1))
    names = [r[0].decode() for r in rows]
    parents = np.array([int(r[1]) for r in rows], np.int64)
    nums = np.array([[float(x) for x in r[2:]] for r in rows], np.float64).reshape(-1, 6)
    meshes = []
    pos = text.find(b"{", jm.end())
    while pos >= 0:                     # after the joints, every '{' opens a mesh (bytes.find: fast)
        end = text.find(b"}", pos)
        end = len(text) if end < 0 else end
        blk = text[pos + 1:end]
        sh = re.search(rb'shader\s+"([^"]*)"', blk[:4096])
        cut = []
        for key in (b"numverts", b"numtris", b"numweights"):
            i = blk.find(key)
            m = re.match(key + rb"\s+\d+", blk[i:i + 64]) if i >= 0 else None
            if m is None:
                raise ValueError(f"no {key.decode()} in mesh {len(meshes)}")
            cut.append((i, i + m.end()))
        v = _section(blk[cut[0][1]:cut[1][0]], b"vert", 5)
        t = _section(blk[cut[1][1]:cut[2][0]], b"tri", 4)
        w = _section(blk[cut[2][1]:], b"weight", 6)
        pos = text.find(b"{", end)
        start, count = v[:, 3].astype(np.int64), v[:, 4].astype(np.int64)
        wj, bias, off = w[:, 1].astype(np.int64), w[:, 2].copy(), w[:, 3:6].copy()
        jr = _qmat(nums[:, 3:6])
        contrib = (_mv(jr[wj], off) + nums[wj, 0:3]) * bias[:, None]
        bind = np.add.reduceat(contrib, start, axis=0) if start.size else np.zeros((0, 3))
        meshes.append(SubMesh(shader=sh.group(1).decode() if sh else "", uv=v[:, 1:3].copy(), start=start,
                              count=count, tris=t[:, 1:4].astype(np.int64), weight_joint=wj, bias=bias,
                              offset=off, bind=bind))
    return MeshModel(names=names, parents=parents, joint_pos=nums[:, 0:3].copy(),
                     joint_quat=nums[:, 3:6].copy(), meshes=meshes, data=data)


# ============================================================================================= anim
@dataclass
class AnimModel:
    names: list[str]
    parents: np.ndarray       # (J,)
    flags: np.ndarray         # (J,) int64
    start: np.ndarray         # (J,) int64
    baseframe: np.ndarray     # (J, 6) parent-relative, as printed
    frames: np.ndarray        # (F, C) as printed
    bounds: np.ndarray        # (F, 6) min xyz, max xyz, as printed
    frame_rate: int
    data: bytes = field(repr=False, default=b"")
    root_offset: tuple = (0.0, 0.0, 0.0)
    pose: np.ndarray | None = field(repr=False, default=None)   # (F, J, 6) file pose (engine_pose)

    @property
    def num_frames(self) -> int:
        return int(self.frames.shape[0])

    @property
    def num_components(self) -> int:
        return int(self.frames.shape[1])


def engine_pose(flags, start, baseframe, frames) -> np.ndarray:
    """(F, J, 6) parent-relative pose of every frame as the engine builds it (§5.3): the baseframe with
    each joint's frame values applied in flag-bit order (Tx Ty Tz Qx Qy Qz, unset bits skipped)."""
    frames = np.asarray(frames, np.float64)
    nf = frames.shape[0]
    pose = np.repeat(np.asarray(baseframe, np.float64)[None], nf, axis=0)
    for j, (fl, st) in enumerate(zip(np.asarray(flags).tolist(), np.asarray(start).tolist())):
        k = st
        for b in range(6):
            if fl >> b & 1:
                pose[:, j, b] = frames[:, k]
                k += 1
    return pose


def _model_space(pose, parents):
    """Parent-relative (F, J, 6) -> model-space rotations (J, 3, 3, F) and translations (J, 3, F)
    (joint-major, frames last), composed down ``parents``: R_j = R_p R_local, t_j = t_p + R_p t_local."""
    pj = np.ascontiguousarray(np.transpose(pose, (1, 2, 0)))        # (J, 6, F)
    x, y, z = pj[:, 3], pj[:, 4], pj[:, 5]
    w = -np.sqrt(np.abs(1.0 - (x * x + y * y + z * z)))              # the stored-xyz convention
    rl = np.empty(pj.shape[:1] + (3, 3) + pj.shape[2:])
    rl[:, 0, 0] = 1 - 2 * (y * y + z * z)
    rl[:, 0, 1] = 2 * (x * y - z * w)
    rl[:, 0, 2] = 2 * (x * z + y * w)
    rl[:, 1, 0] = 2 * (x * y + z * w)
    rl[:, 1, 1] = 1 - 2 * (x * x + z * z)
    rl[:, 1, 2] = 2 * (y * z - x * w)
    rl[:, 2, 0] = 2 * (x * z - y * w)
    rl[:, 2, 1] = 2 * (y * z + x * w)
    rl[:, 2, 2] = 1 - 2 * (x * x + y * y)
    tl = pj[:, 0:3]
    r = np.empty_like(rl)
    t = np.empty_like(tl)
    for j, p in enumerate(np.asarray(parents).tolist()):
        if p < 0:
            r[j], t[j] = rl[j], tl[j]
            continue
        rp, rj, out = r[p], rl[j], r[j]
        for i in range(3):
            for k in range(3):
                out[i, k] = rp[i, 0] * rj[0, k] + rp[i, 1] * rj[1, k] + rp[i, 2] * rj[2, k]
            t[j, i] = t[p, i] + rp[i, 0] * tl[j, 0] + rp[i, 1] * tl[j, 1] + rp[i, 2] * tl[j, 2]
    return r, t


def _engine_frame(pose, baseframe, engine: bool):
    if not engine:
        return pose
    pose = pose.copy()
    pose[:, 0, 0:3] -= np.asarray(baseframe, np.float64)[0, 0:3]     # LoadAnim: root -= baseframe[0].t
    return pose


def skin_frames(mesh: MeshModel, pose, engine_baseframe=None, batch: int = 3_000_000):
    """Exact (F, 3) min and max of every vertex of every mesh skinned with each frame of ``pose``
    (F, J, 6) parent-relative; with ``engine_baseframe`` the root's baseframe translation is subtracted
    first (the engine's frame). Vertex = Σ bias·(R_j·offset + t_j) over its weights, computed as
    Σ [R_j | t_j]·(bias·offset, bias): one matrix product per joint for all its weights and frames."""
    if engine_baseframe is not None:
        pose = _engine_frame(pose, engine_baseframe, True)
    nf, nj = pose.shape[0], len(mesh.names)
    lo = np.full((nf, 3), np.inf)
    hi = np.full((nf, 3), -np.inf)
    prep = []
    for m in mesh.meshes:
        if not m.start.size:
            continue
        order = np.argsort(m.weight_joint, kind="stable")
        h = np.concatenate([m.offset * m.bias[:, None], m.bias[:, None]], axis=1)[order].T   # (4, W)
        cuts = np.searchsorted(m.weight_joint[order], np.arange(nj + 1))
        inv = np.empty_like(order)
        inv[order] = np.arange(order.size)
        prep.append((np.ascontiguousarray(h), cuts, inv, m.start))
    nw = max(1, max((p[0].shape[1] for p in prep), default=1))
    fb = max(1, batch // (3 * nw))
    for a in range(0, nf, fb):
        b = min(nf, a + fb)
        r, t = _model_space(pose[a:b], mesh.parents)                  # (J, 3, 3, f), (J, 3, f)
        mt = np.concatenate([r, t[:, :, None]], axis=2)               # (J, 3, 4, f) = [R | t]
        mt = np.ascontiguousarray(np.transpose(mt, (0, 3, 1, 2))).reshape(nj, (b - a) * 3, 4)
        for h, cuts, inv, start in prep:
            c = np.empty(((b - a) * 3, h.shape[1]))
            for j in range(nj):
                if cuts[j] < cuts[j + 1]:
                    c[:, cuts[j]:cuts[j + 1]] = mt[j] @ h[:, cuts[j]:cuts[j + 1]]
            verts = np.add.reduceat(c[:, inv], start, axis=1)           # (f*3, V), weights back in order
            lo[a:b] = np.minimum(lo[a:b], verts.min(axis=1).reshape(b - a, 3))
            hi[a:b] = np.maximum(hi[a:b], verts.max(axis=1).reshape(b - a, 3))
    return lo, hi


def _conservative(mesh: MeshModel, pose):
    nj = len(mesh.names)
    rad = np.full(nj, -1.0)
    for m in mesh.meshes:
        if m.weight_joint.size:
            np.maximum.at(rad, m.weight_joint, np.linalg.norm(m.offset, axis=1))
    used = np.flatnonzero(rad >= 0)
    rad = rad[used] * (1 + 1e-9) + 1e-6
    nf = pose.shape[0]
    lo, hi = np.empty((nf, 3)), np.empty((nf, 3))
    fb = max(1, 4_000_000 // max(1, nj * 12))
    for a in range(0, nf, fb):
        b = min(nf, a + fb)
        _, t = _model_space(pose[a:b], mesh.parents)
        t = t[used]
        lo[a:b] = (t - rad[:, None, None]).min(axis=0).T
        hi[a:b] = (t + rad[:, None, None]).max(axis=0).T
    return lo, hi


def _joint_extent(parents, pose, margin: float):
    nf = pose.shape[0]
    lo, hi = np.empty((nf, 3)), np.empty((nf, 3))
    fb = max(1, 4_000_000 // max(1, len(parents) * 12))
    for a in range(0, nf, fb):
        b = min(nf, a + fb)
        _, t = _model_space(pose[a:b], parents)
        lo[a:b], hi[a:b] = t.min(axis=0).T - margin, t.max(axis=0).T + margin
    return lo, hi


def _anim_motion(skel: _Skeleton, rng, nframes: int, frame_rate: int,
                 root_offset, baseframe_mode: str):
    """(base_q (J, 6), pose_q (F, J, 6)) int64, parent-relative, quaternions quantised."""
    n = len(skel.names)
    pos, xyz = skel.pos, skel.xyz
    jr = _qmat(xyz)
    jq = _qfull(xyz)
    lt = pos.copy()
    lq = jq.copy()
    for j in range(n):
        p = int(skel.parents[j])
        if p >= 0:
            lt[j] = _mtv(jr[p], pos[j] - pos[p])
            lq[j] = _qneg_w(_qmul(_qconj(jq[p]), jq[j]))
    lt[0] += np.asarray(root_offset, np.float64)
    base_t_q = _q(lt)
    base_r_q = _q_quat(lq[:, :3])
    base_q = np.concatenate([base_t_q, base_r_q], axis=1)
    base_t, base_r = _v(base_t_q), _qfull(_v(base_r_q))

    # what moves: 0 static, 1 rotation, 2 rotation + translation, 3 a random subset of components
    u = rng.random(n)
    kind = np.where(u < 0.2, 0, np.where(u < 0.75, 1, np.where(u < 0.9, 2, 3)))
    subset = rng.integers(1, 64, n)
    axes = _unit(rng, n)
    amp_r = np.radians(rng.uniform(5.0, 35.0, n))
    amp_t = rng.uniform(0.3, 2.0, (n, 3))
    amp_c = rng.uniform(0.02, 0.15, (n, 3))
    cyc = rng.integers(1, 3, n)
    phase = rng.uniform(0.0, 2 * np.pi, (n, 2))
    period = max(nframes - 1, 2)          # cyclic: the last frame repeats the first (but root motion)
    f = np.arange(nframes, dtype=np.float64)

    def wave(js, k):                      # (len(js), F) motion curve, 0 at frame 0 with "frame0"
        w = np.sin(2 * np.pi * cyc[js, None] * f[None, :] / period + phase[js, k, None])
        return w - w[:, :1] if baseframe_mode == "frame0" else w

    pose_q = np.empty((n, nframes, 6), np.int64)          # joint-major while it is built
    pose_q[:] = base_q[:, None, :]
    spin = np.flatnonzero((kind == 1) | (kind == 2))
    if spin.size:
        d = _axis_angle(axes[spin, None, :], amp_r[spin, None] * wave(spin, 0))
        rq = _qneg_w(_qmul(np.broadcast_to(base_r[spin, None, :], d.shape), d))
        pose_q[spin, :, 3:] = _q_quat(rq[..., :3])
    move = np.flatnonzero(kind == 2)
    if move.size:
        pose_q[move, :, :3] = _q(base_t[move, None, :] + amp_t[move, None, :] * wave(move, 1)[..., None])
    sub = np.flatnonzero(kind == 3)
    if sub.size:                          # vary the chosen components directly (quaternion x y z too)
        bits = ((subset[sub, None] >> np.arange(6)[None]) & 1).astype(bool)       # (S, 6)
        wv = wave(sub, 1)[..., None]
        t = base_t[sub, None, :] + amp_t[sub, None, :] * wv
        pose_q[sub, :, :3] = np.where(bits[:, None, :3], _q(t), base_t_q[sub, None, :])
        mq = np.broadcast_to(bits[:, None, 3:], (sub.size, nframes, 3))
        qx = np.where(mq, base_r[sub, None, :3] + amp_c[sub, None, :] * wv, _v(base_r_q)[sub, None, :])
        pose_q[sub, :, 3:] = np.where(mq, _q_quat(qx, moving=mq), base_r_q[sub, None, :])
    # the root walks forward (not cyclic: root motion) and bobs
    speed = min(40.0, 2000.0 * frame_rate / max(nframes, 1))
    root_t = np.repeat(base_t[0][None], nframes, axis=0)
    if nframes > 1:
        root_t[:, 0] = base_t[0, 0] + speed * f / frame_rate
        root_t[:, 2] = base_t[0, 2] + 1.5 * np.sin(2 * np.pi * 2 * f / period)
    pose_q[0, :, 0] = _q(root_t[:, 0])
    pose_q[0, :, 2] = _q(root_t[:, 2])
    pose_q = np.ascontiguousarray(np.swapaxes(pose_q, 0, 1))      # (F, J, 6)
    if baseframe_mode == "frame0" and nframes:
        pose_q[0] = base_q
    return base_q, pose_q


def _anim_text(names, parents, flags, start, bounds_q, base_q, frames_q, frame_rate, commandline,
               comments: bool) -> bytes:
    nf, nc = frames_q.shape
    n = len(names)
    out = [(f'MD5Version 10\ncommandline "{commandline}"\n\nnumFrames {nf}\nnumJoints {n}\n'
            f"frameRate {frame_rate}\nnumAnimatedComponents {nc}\n\nhierarchy {{\n").encode()]
    lines = []
    for j in range(n):
        p = int(parents[j])
        line = f'\t"{names[j]}"\t{p} {int(flags[j])} {int(start[j])}'
        if comments:
            bits = " ".join(BITS[b] for b in range(6) if flags[j] >> b & 1)
            note = " ".join(x for x in (names[p] if p >= 0 else "", f"( {bits} )" if bits else "") if x)
            if note:
                line += f"\t// {note}"
        lines.append(line + "\n")
    out.append("".join(lines).encode() + b"}\n\nbounds {\n")
    lo, hi = bounds_q[:, :3], bounds_q[:, 3:]
    out.append(_rows(nf, lambda a, b: [
        b"\t( ", _col_num(lo[a:b, 0]), b" ", _col_num(lo[a:b, 1]), b" ", _col_num(lo[a:b, 2]), b" ) ( ",
        _col_num(hi[a:b, 0]), b" ", _col_num(hi[a:b, 1]), b" ", _col_num(hi[a:b, 2]), b" )\n"]))
    out.append(b"}\n\nbaseframe {\n")
    out.append(_rows(n, lambda a, b: [
        b"\t( ", _col_num(base_q[a:b, 0]), b" ", _col_num(base_q[a:b, 1]), b" ", _col_num(base_q[a:b, 2]),
        b" ) ( ", _col_num(base_q[a:b, 3]), b" ", _col_num(base_q[a:b, 4]), b" ", _col_num(base_q[a:b, 5]),
        b" )\n"]))
    out.append(b"}\n\n")
    if nc == 0:
        out.append(b"".join(f"frame {f} {{\n}}\n\n".encode() for f in range(nf)))
        return b"".join(out)
    # one line per animated joint: "\t" before a joint's first value, " " between, "\n" after its last
    owner = np.repeat(np.arange(n), [bin(int(x)).count("1") for x in flags])
    first = np.r_[True, owner[1:] != owner[:-1]].astype(np.int64)
    last = np.r_[owner[1:] != owner[:-1], True].astype(np.int64)
    per = max(1, _CHUNK // nc)
    for a in range(0, nf, per):
        b = min(nf, a + per)
        k = b - a
        text, lens = _render(k * nc, [_col_pick((b" ", b"\t"), np.tile(first, k)), _col_num(frames_q[a:b]),
                                      _col_pick((b"", b"\n"), np.tile(last, k))], lengths=True)
        ends = np.concatenate([[0], np.cumsum(lens.reshape(k, nc).sum(axis=1))]).tolist()
        mv = memoryview(text)
        out.append(b"".join(b"frame %d {\n%s}\n\n" % (a + i, mv[ends[i]:ends[i + 1]]) for i in range(k)))
    return b"".join(out)


_FLAGS = ("mixed", "all")
_BOUNDS = ("exact", "conservative", "naive", "joints")
_BASEFRAME = ("frame0", "rest")


def make_anim(mesh: MeshModel | None = None, *, joints: int = 12, frames: int = 10, seed: int = 0,
              flags: str = "mixed", frame_rate: int = 24, root_offset=(0.0, 0.0, 0.0),
              bounds: str | None = None, pad: float = 0.0, baseframe: str = "frame0",
              margin: float = 8.0, crlf: bool = False, comments: bool = True) -> AnimModel:
    """A valid md5anim for ``mesh`` (its skeleton; ``joints`` only without a mesh, then the skeleton
    of ``make_mesh(joints=joints, seed=seed)``). ``bounds`` defaults to "exact" with a mesh and to
    "joints" without one (the only mode that needs no mesh; ``margin`` units around the joints)."""
    if frames < 1:
        raise ValueError("frames must be >= 1")
    if frame_rate < 1 or int(frame_rate) != frame_rate:
        raise ValueError("frame_rate must be an integer >= 1")
    if flags not in _FLAGS:
        raise ValueError(f"flags must be one of {_FLAGS}")
    if baseframe not in _BASEFRAME:
        raise ValueError(f"baseframe must be one of {_BASEFRAME}")
    bounds = bounds or ("exact" if mesh is not None else "joints")
    if bounds not in _BOUNDS:
        raise ValueError(f"bounds must be one of {_BOUNDS}")
    if mesh is None and bounds != "joints":
        raise ValueError(f'bounds="{bounds}" needs a mesh')
    frame_rate = int(frame_rate)
    skel = _mesh_skeleton(mesh) if mesh is not None else _make_skeleton(joints, seed)
    if skel.parents.size == 0 or skel.parents[0] >= 0 or (skel.parents[1:] >= np.arange(1, skel.parents.size)).any():
        raise ValueError("the mesh's hierarchy is not valid (joint 0 root, parents before children)")
    n = len(skel.names)
    rng = np.random.default_rng([seed, 2])
    base_q, pose_q = _anim_motion(skel, rng, frames, frame_rate, root_offset, baseframe)
    if flags == "all":
        bits = np.ones((n, 6), bool)
    else:
        bits = (pose_q != base_q[None]).any(axis=0)
    flag_v = (bits * (1 << np.arange(6))[None]).sum(axis=1).astype(np.int64)
    pop = bits.sum(axis=1)
    start = np.where(pop > 0, np.concatenate([[0], np.cumsum(pop)[:-1]]), 0).astype(np.int64)
    frames_q = pose_q.reshape(frames, n * 6)[:, bits.reshape(-1)]     # joint order, then bit order
    base_v, frames_v = _v(base_q), _v(frames_q)
    # the pose as the engine rebuilds it from the printed values (must be the generator's pose)
    pose = engine_pose(flag_v, start, base_v, frames_v)
    assert np.array_equal(pose, _v(pose_q)), "internal: flags/frames do not rebuild the pose"
    if bounds == "exact":
        lo, hi = skin_frames(mesh, pose, engine_baseframe=base_v)
    elif bounds == "naive":
        lo, hi = skin_frames(mesh, pose)
    elif bounds == "conservative":
        lo, hi = _conservative(mesh, _engine_frame(pose, base_v, True))
    else:
        lo, hi = _joint_extent(skel.parents, _engine_frame(pose, base_v, True), margin)
    pad_q = int(round(pad * SCALE))
    bounds_q = np.concatenate([_q_floor(lo) - pad_q, _q_ceil(hi) + pad_q], axis=1)
    ro = tuple(float(x) for x in root_offset)
    cmd = (f"tests.generate anim frames={frames} flags={flags} bounds={bounds} baseframe={baseframe} "
           f"root_offset={ro[0]:g},{ro[1]:g},{ro[2]:g} seed={seed}")
    data = _anim_text(skel.names, skel.parents, flag_v, start, bounds_q, base_q, frames_q, frame_rate,
                      cmd, comments)
    if crlf:
        data = data.replace(b"\n", b"\r\n")
    return AnimModel(names=list(skel.names), parents=skel.parents.copy(), flags=flag_v, start=start,
                     baseframe=base_v, frames=frames_v, bounds=_v(bounds_q), frame_rate=frame_rate,
                     data=data, root_offset=ro, pose=pose)


# =========================================================================================== camera
def make_camera(frames: int = 20, cuts: Sequence[int] | None = None, seed: int = 0, frame_rate: int = 24,
                crlf: bool = False) -> bytes:
    """A valid md5camera. ``cuts`` default: a few seeded cut frames (none below 6 frames); given cuts
    must be strictly ascending within 1..frames-2. Each shot moves the camera along a line while it
    turns and zooms a little; at a cut the next shot starts elsewhere."""
    if frames < 1:
        raise ValueError("frames must be >= 1")
    if frame_rate < 1 or int(frame_rate) != frame_rate:
        raise ValueError("frame_rate must be an integer >= 1")
    rng = np.random.default_rng([seed, 4])
    if cuts is None:
        k = min(3, max(0, (frames - 2) // 5))          # spread out: every shot has >= 2 frames
        cuts = [int(round((i + 1) * frames / (k + 1))) + int(rng.integers(-1, 2)) for i in range(k)]
    cuts = [int(c) for c in cuts]
    if any(c < 1 or c > frames - 2 for c in cuts) or any(b <= a for a, b in zip(cuts, cuts[1:])):
        raise ValueError("cuts must be strictly ascending within 1..frames-2")
    shot = np.searchsorted(np.array(cuts, np.int64), np.arange(frames), side="left")   # frame c ends a shot
    ns = len(cuts) + 1
    p0 = rng.uniform(-512, 512, (ns, 3)) * np.array([1, 1, 0.25]) + np.array([0, 0, 96])
    vel = _unit(rng, ns) * rng.uniform(0, 6, (ns, 1)) * np.array([1, 1, 0.2])
    yaw0 = rng.uniform(-0.8 * np.pi, 0.8 * np.pi, ns)
    dyaw = rng.uniform(-0.03, 0.03, ns)
    pitch0 = rng.uniform(-0.3, 0.3, ns)
    fov0 = rng.uniform(50, 100, ns)
    dfov = rng.uniform(-0.3, 0.3, ns)
    first = np.concatenate([[0], np.array(cuts, np.int64) + 1])
    t = (np.arange(frames) - first[shot]).astype(np.float64)
    pos = np.clip(p0[shot] + vel[shot] * t[:, None], -1e5, 1e5)
    yaw = np.clip(yaw0[shot] + dyaw[shot] * t, -0.9 * np.pi, 0.9 * np.pi)   # |w| stays away from 0
    pitch = np.clip(pitch0[shot] + 0.002 * t, -1.2, 1.2)
    q = _qneg_w(_qmul(_axis_angle(np.array([0.0, 0.0, 1.0]), yaw), _axis_angle(np.array([0.0, 1.0, 0.0]), pitch)))
    fov = np.clip(fov0[shot] + dfov[shot] * t, 20.0, 110.0)
    pq, qq, fq = _q(pos), _q_quat(q[:, :3]), _q(fov)
    head = (f'MD5Version 10\ncommandline "tests.generate camera frames={frames} seed={seed}"\n\n'
            f"numFrames {frames}\nframeRate {int(frame_rate)}\nnumCuts {len(cuts)}\n\ncuts {{\n"
            + "".join(f"\t{c}\n" for c in cuts) + "}\n\ncamera {\n").encode()
    body = _rows(frames, lambda a, b: [
        b"\t( ", _col_num(pq[a:b, 0]), b" ", _col_num(pq[a:b, 1]), b" ", _col_num(pq[a:b, 2]), b" ) ( ",
        _col_num(qq[a:b, 0]), b" ", _col_num(qq[a:b, 1]), b" ", _col_num(qq[a:b, 2]), b" ) ",
        _col_num(fq[a:b]), b"\n"])
    data = head + body + b"}\n"
    return data.replace(b"\n", b"\r\n") if crlf else data


# ============================================================================================== def
def _valid_alias(alias: str) -> bool:
    """The engine needs a non-digit character at index >= 1 (so 'x', 'x1', '7' are rejected, §6.3)."""
    return len(alias) >= 2 and any(not ch.isdigit() for ch in alias[1:]) and alias.isidentifier()


def make_def(models: list[tuple[str, str, list[tuple[str, str]]]], *, quote: bool = True,
             comments: bool = True) -> bytes:
    """Doom 3 model decls: ``model NAME { mesh PATH  anim ALIAS PATH ... }`` for each
    (name, mesh path, [(alias, anim path)]). Paths are relative to the game base directory
    (e.g. models/md5/monsters/imp/imp.md5mesh), written quoted or (quote=False) bare."""
    out = ["// model decls written by tests.generate\n\n" if comments else ""]
    seen_models = set()
    for name, mesh_path, anims in models:
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) or name in seen_models:
            raise ValueError(f"bad or duplicate model name {name!r}")
        seen_models.add(name)
        paths = [mesh_path] + [p for _, p in anims]
        for p in paths:
            if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_/.\-]*", p) or p.startswith("/"):
                raise ValueError(f"bad decl path {p!r} (relative, no spaces or quotes)")
        if not mesh_path.endswith(".md5mesh"):
            raise ValueError("the mesh path must end in .md5mesh (case-sensitive in the engine)")
        aliases = set()
        for alias, p in anims:
            if not _valid_alias(alias) or alias in aliases:
                raise ValueError(f"invalid or duplicate anim alias {alias!r}")
            if not p.endswith(".md5anim"):
                raise ValueError("anim paths must end in .md5anim")
            aliases.add(alias)

        def w(p):
            return f'"{p}"' if quote else p
        out.append(f"model {name} {{\n\tmesh\t\t{w(mesh_path)}\n")
        out.extend(f"\tanim\t{alias}\t{w(p)}\n" for alias, p in anims)
        out.append("}\n\n")
    return "".join(out).encode()


# ============================================================================================ sizes
def _mesh_bytes_per_vert(seed: int, joints: int, weights_per_vert: int, n: int = 4096):
    m = make_mesh(joints=joints, meshes=1, verts=n, weights_per_vert=weights_per_vert, seed=seed, comments=True)
    sm = m.meshes[0]
    head = len(make_mesh(joints=joints, meshes=1, verts=3, weights_per_vert=weights_per_vert, seed=seed).data)
    # index-valued fields per vert: vert index + start, 4 per tri, 1 per weight
    fields = 2 + 4 * sm.tris.shape[0] / n + sm.weight_joint.size / n
    return (len(m.data) - head) / n, fields, head, n


def _digits_of(x: float) -> float:
    return math.log10(max(x, 1.0)) + 1.0


def mesh_of_size(mb: float, seed: int = 0, *, joints: int = 64, weights_per_vert: int = 3,
                 **kwargs) -> MeshModel:
    """A valid one-mesh md5mesh of about ``mb`` megabytes (1e6 bytes; typically within a few %)."""
    bpv, fields, head, n0 = _mesh_bytes_per_vert(seed, joints, weights_per_vert)
    target = mb * 1e6
    n = max(3, int((target - head) / bpv))
    for _ in range(3):      # index fields get longer with the vertex count
        extra = fields * (_digits_of(n) - _digits_of(n0))
        n = max(3, int((target - head) / (bpv + extra)))
    return make_mesh(joints=joints, meshes=1, verts=n, weights_per_vert=weights_per_vert, seed=seed, **kwargs)


def anim_of_size(mb: float, mesh: MeshModel | None = None, seed: int = 0, *, joints: int = 64,
                 bounds: str | None = None, **kwargs) -> AnimModel:
    """A valid md5anim of about ``mb`` megabytes. Bounds default to "conservative" with a mesh (exact
    skinning of big pairs is slow) and to "joints" without one."""
    bounds = bounds or ("conservative" if mesh is not None else "joints")
    kw = dict(kwargs, seed=seed, bounds=bounds)
    if mesh is None:
        kw["joints"] = joints
    f1, f2 = 8, 24
    s1 = len(make_anim(mesh, frames=f1, **kw).data)
    s2 = len(make_anim(mesh, frames=f2, **kw).data)
    per = (s2 - s1) / (f2 - f1)
    frames = max(1, int(round((mb * 1e6 - (s1 - f1 * per)) / max(per, 1.0))))
    return make_anim(mesh, frames=frames, **kw)


# ============================================================================================ files
_MESH_ARGS = set(inspect.signature(make_mesh).parameters) - {"seed"}
_ANIM_ARGS = set(inspect.signature(make_anim).parameters) - {"mesh", "seed", "joints"}


def write_pair(folder, name: str = "gen", *, seed: int = 0, anim_name: str = "idle", **kwargs):
    """Write NAME.md5mesh and NAME_ANIM.md5anim (a valid pair) into ``folder``; keyword arguments go to
    make_mesh or make_anim by name (``joints`` to the mesh). Returns (mesh_path, anim_path)."""
    unknown = set(kwargs) - _MESH_ARGS - _ANIM_ARGS
    if unknown:
        raise TypeError(f"unknown arguments {sorted(unknown)}")
    os.makedirs(folder, exist_ok=True)
    mesh = make_mesh(seed=seed, **{k: v for k, v in kwargs.items() if k in _MESH_ARGS})
    anim = make_anim(mesh, seed=seed, **{k: v for k, v in kwargs.items() if k in _ANIM_ARGS})  # crlf, comments: both
    mp = os.path.join(folder, f"{name}.md5mesh")
    ap = os.path.join(folder, f"{name}_{anim_name}.md5anim")
    with open(mp, "wb") as fh:
        fh.write(mesh.data)
    with open(ap, "wb") as fh:
        fh.write(anim.data)
    return mp, ap


# ============================================================================================== CLI
def _offset(s: str):
    v = [float(x) for x in s.split(",")]
    if len(v) != 3:
        raise argparse.ArgumentTypeError("expected X,Y,Z")
    return tuple(v)


def _mesh_args(p):
    p.add_argument("--joints", type=int, default=None, help="joints (default 12, 64 with --size-mb)")
    p.add_argument("--meshes", type=int, default=1)
    p.add_argument("--verts", type=int, default=300, help="vertices per mesh")
    p.add_argument("--weights-per-vert", type=int, default=3, help="most weights per vertex")
    p.add_argument("--fixed-weights", action="store_true", help="exactly --weights-per-vert weights per vertex")


def _anim_args(p):
    p.add_argument("--frames", type=int, default=10)
    p.add_argument("--frame-rate", type=int, default=24)
    p.add_argument("--flags", choices=_FLAGS, default="mixed")
    p.add_argument("--bounds", choices=_BOUNDS, default=None,
                   help="default: exact with a mesh (conservative with --size-mb), joints without")
    p.add_argument("--pad", type=float, default=0.0, help="units added to each side of the bounds")
    p.add_argument("--root-offset", type=_offset, default=(0.0, 0.0, 0.0), metavar="X,Y,Z")
    p.add_argument("--baseframe", choices=_BASEFRAME, default="frame0")


def _common(p, out_help):
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--size-mb", type=float, default=None, help="pick the counts to reach about N MB")
    p.add_argument("--crlf", action="store_true")
    p.add_argument("--no-comments", action="store_true")
    p.add_argument("-o", "--output", required=True, help=out_help)


def _build_mesh(a) -> MeshModel:
    kw = dict(weights_per_vert=a.weights_per_vert, vary_weights=not a.fixed_weights, crlf=a.crlf,
              comments=not a.no_comments)
    if a.size_mb is not None:
        return mesh_of_size(a.size_mb, a.seed, joints=a.joints or 64, **kw)
    return make_mesh(joints=a.joints or 12, meshes=a.meshes, verts=a.verts, seed=a.seed, **kw)


def _build_anim(a, mesh: MeshModel | None) -> AnimModel:
    kw = dict(flags=a.flags, frame_rate=a.frame_rate, root_offset=a.root_offset, pad=a.pad,
              baseframe=a.baseframe, crlf=a.crlf, comments=not a.no_comments, bounds=a.bounds)
    if a.size_mb is not None:
        return anim_of_size(a.size_mb, mesh, a.seed, joints=a.joints or 64, **kw)
    return make_anim(mesh, joints=a.joints or 12, frames=a.frames, seed=a.seed, **kw)


def _write(path: str, data: bytes) -> None:
    d = os.path.dirname(path)
    if d:
        os.makedirs(d, exist_ok=True)
    with open(path, "wb") as fh:
        fh.write(data)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.generate", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    pm = sub.add_parser("mesh", help="write an .md5mesh")
    _mesh_args(pm)
    _common(pm, "the .md5mesh to write")
    pa = sub.add_parser("anim", help="write an .md5anim")
    pa.add_argument("--joints", type=int, default=None, help="skeleton size without --mesh")
    pa.add_argument("--mesh", help="an .md5mesh written by this module: animate its skeleton, bound its mesh")
    _anim_args(pa)
    _common(pa, "the .md5anim to write")
    pp = sub.add_parser("pair", help="write NAME.md5mesh and NAME_idle.md5anim into a folder")
    _mesh_args(pp)
    _anim_args(pp)
    pp.add_argument("--name", default="gen")
    pp.add_argument("--anim-name", default="idle")
    pp.add_argument("--def", dest="def_file", action="store_true",
                    help="also write FOLDER/NAME.def binding them (paths relative to FOLDER)")
    _common(pp, "the folder to write into (--size-mb applies to the mesh and to the anim)")
    pc = sub.add_parser("camera", help="write an .md5camera")
    pc.add_argument("--frames", type=int, default=20)
    pc.add_argument("--frame-rate", type=int, default=24)
    pc.add_argument("--cuts", default=None, help="comma-separated cut frames (default: seeded)")
    pc.add_argument("--seed", type=int, default=0)
    pc.add_argument("--crlf", action="store_true")
    pc.add_argument("-o", "--output", required=True)
    pd = sub.add_parser("def", help="write a .def with one model decl")
    pd.add_argument("--model", required=True)
    pd.add_argument("--mesh", required=True, help="mesh path relative to the game base directory")
    pd.add_argument("--anim", action="append", default=[], metavar="ALIAS=PATH")
    pd.add_argument("--bare", action="store_true", help="unquoted paths")
    pd.add_argument("-o", "--output", required=True)
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    try:
        if a.cmd == "mesh":
            m = _build_mesh(a)
            _write(a.output, m.data)
            nv = sum(s.start.size for s in m.meshes)
            nw = sum(s.weight_joint.size for s in m.meshes)
            what = f"{len(m.names)} joints, {len(m.meshes)} meshes, {nv} verts, {nw} weights"
            size = len(m.data)
        elif a.cmd == "anim":
            mesh = None
            if a.mesh:
                with open(a.mesh, "rb") as fh:
                    mesh = parse_mesh(fh.read())
            an = _build_anim(a, mesh)
            _write(a.output, an.data)
            what = f"{len(an.names)} joints, {an.num_frames} frames, {an.num_components} components"
            size = len(an.data)
        elif a.cmd == "pair":
            if a.size_mb is not None and a.bounds is None:
                a.bounds = "conservative"
            m = _build_mesh(a)
            an = _build_anim(a, m)
            mp = os.path.join(a.output, f"{a.name}.md5mesh")
            apath = os.path.join(a.output, f"{a.name}_{a.anim_name}.md5anim")
            _write(mp, m.data)
            _write(apath, an.data)
            if a.def_file:
                _write(os.path.join(a.output, f"{a.name}.def"),
                       make_def([(a.name, f"{a.name}.md5mesh", [(a.anim_name, f"{a.name}_{a.anim_name}.md5anim")])]))
            what = f"{mp} + {apath}: {len(m.names)} joints, {an.num_frames} frames"
            size = len(m.data) + len(an.data)
        elif a.cmd == "camera":
            cuts = [int(c) for c in a.cuts.split(",") if c.strip()] if a.cuts is not None else None
            data = make_camera(a.frames, cuts, a.seed, a.frame_rate, crlf=a.crlf)
            _write(a.output, data)
            what, size = f"{a.frames} frames", len(data)
        else:
            anims = []
            for spec in a.anim:
                alias, sep, path = spec.partition("=")
                if not sep:
                    raise ValueError(f"--anim {spec!r}: expected ALIAS=PATH")
                anims.append((alias, path))
            data = make_def([(a.model, a.mesh, anims)], quote=not a.bare)
            _write(a.output, data)
            what, size = f"model {a.model}", len(data)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{a.output}: {what}, {size / 1e6:.2f} MB ({time.perf_counter() - t0:.2f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
