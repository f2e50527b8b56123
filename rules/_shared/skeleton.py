"""Shared skeleton analyses for md5mesh joints and md5anim hierarchies.

``ctx.skeleton`` gives (names, parents, block); the helpers here name joints in messages, find
the roots, and compute the frame-applied orientations of an anim (docs/engine.md §5.3)
once per context. Everything is vectorised; loops run only over offending joints.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rules._shared.anim import joint_label, spans  # noqa: F401  (joint_label re-exported)
from rules._shared.header import declared
from rules._shared.tolerance import beyond

# where a joint's orientation sits in its record, and the path segment naming it
ORIENTATION = "orientation"


def sentence(text: str) -> str:
    """Capitalise the first letter only (names inside stay as written)."""
    return text[:1].upper() + text[1:]


def root_indices(ctx) -> np.ndarray:
    """Indices of the joints the engine treats as roots (any negative parent)."""
    def compute():
        p, ok = parents(ctx)
        return np.flatnonzero(ok & (p < 0))
    return ctx.shared("skeleton.roots", compute)


def quat_norm2(block) -> np.ndarray:
    """x² + y² + z² of each record's stored orientation (NaN where unreadable)."""
    q = block.cols("qx", "qy", "qz")
    return np.einsum("ij,ij->i", q, q)


@dataclass(frozen=True)
class FrameQuatExcess:
    """One joint whose frame-applied orientation exceeds unit length in some frames."""

    joint: int
    frame: int          # position in the frames block of the worst frame
    norm2: float        # x² + y² + z² in that frame
    frames: int         # how many frames exceed the tolerance
    component: int      # index (within a frame) of the joint's first animated Q component


_Q_BITS = (8, 16, 32)   # Qx, Qy, Qz (docs/engine.md §5.3)
_CHUNK = 1 << 20        # frame values gathered per step, bounds the working memory


def frame_quat_excess(ctx, tolerance: float) -> list[FrameQuatExcess]:
    """Joints whose orientation, baseframe with each frame's components applied, is not unit."""
    return ctx.shared(("skeleton.frame_quat_excess", tolerance), lambda: _frame_quat_excess(ctx, tolerance))


def _frame_quat_excess(ctx, tolerance: float) -> list[FrameQuatExcess]:
    d = ctx.doc
    h, b, fr = getattr(d, "hierarchy", None), getattr(d, "baseframe", None), getattr(d, "frames", None)
    nac = declared(getattr(d, "num_animated_components", None))
    if h is None or b is None or fr is None or not len(fr) or not nac or nac <= 0:
        return []
    nframes = len(fr)
    nf = declared(d.num_frames)
    if nf is not None and nf >= 0:
        nframes = min(nframes, nf)          # extra frames are never read by the engine
    frames = np.flatnonzero(fr.counts[:nframes] == nac)
    sp = spans(ctx)
    nj = min(len(h), len(b))
    flags, start = sp.flags[:nj], sp.start[:nj]
    ok = sp.flags_valid[:nj] & ((flags & 56) != 0) & (start >= 0) & (start + sp.pop[:nj] <= nac)
    joints = np.flatnonzero(ok)
    if not joints.size or not frames.size:
        return []
    fl, st = flags[joints], start[joints]
    base = b.cols("qx", "qy", "qz")[joints]
    comp = np.full((joints.size, 3), -1, dtype=np.int64)
    for a, bit in enumerate(_Q_BITS):
        comp[:, a] = np.where((fl & bit) != 0, st + sp.bits[joints, :a + 3].sum(axis=1), -1)
    limit = 1.0 + tolerance
    worst = np.full(joints.size, -np.inf)
    worst_f = np.zeros(joints.size, dtype=np.int64)
    nbad = np.zeros(joints.size, dtype=np.int64)
    step = max(1, _CHUNK // joints.size)
    for c0 in range(0, frames.size, step):
        fs = frames[c0:c0 + step]
        s = fr.starts[fs][:, None]
        n2 = np.zeros((fs.size, joints.size))
        for a in range(3):
            anim = comp[:, a] >= 0
            if anim.any():
                n2[:, anim] += fr.values[s + comp[anim, a][None, :]] ** 2
            n2[:, ~anim] += base[~anim, a] ** 2
        n2 = np.where(np.isnan(n2), -np.inf, n2)
        bad = beyond(n2, limit)
        nbad += bad.sum(axis=0)
        row = n2.argmax(axis=0)
        val = n2[row, np.arange(joints.size)]
        better = val > worst
        worst[better] = val[better]
        worst_f[better] = fs[row[better]]
    out = []
    for k in np.flatnonzero(nbad):
        first = comp[k][comp[k] >= 0].min()
        out.append(FrameQuatExcess(int(joints[k]), int(worst_f[k]), float(worst[k]), int(nbad[k]), int(first)))
    return out


def parents(ctx) -> tuple[np.ndarray, np.ndarray]:
    """(parents int64 as the engine truncates them, readable bool) of the skeleton's records."""
    def compute():
        block = ctx.skeleton[2]
        if block is None:
            return np.zeros(0, np.int64), np.zeros(0, bool)
        return block.ints("parent"), np.isfinite(block.col("parent"))
    return ctx.shared("skeleton.parents", compute)
