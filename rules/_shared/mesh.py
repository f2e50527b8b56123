"""Shared md5mesh analyses: per-mesh integer columns, weight ranges and valid-row masks.

Each function caches its result on the LintContext (``ctx.shared``), keyed by mesh index, so the
rules that need the same arrays (vertex-without-weights, weight-range-out-of-bounds,
weight-sum-not-one, too-many-weights, unused-weight ...) compute them once. Everything is
vectorised: no Python loop over rows, no allocation by a declared count (only by records present).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from schemas.blocks import engine_ints

from schemas.document import Mesh


@dataclass(frozen=True)
class WeightRanges:
    """The weight range [start, start + count) of every vert of one mesh."""

    start: np.ndarray      # int64, engine-truncated startWeight
    count: np.ndarray      # int64, engine-truncated weight count
    readable: np.ndarray   # bool: both fields are finite numbers (the reader may leave NaN for a gap)
    in_bounds: np.ndarray  # bool: readable and 0 <= start and start + max(count, 0) <= numweights
    valid: np.ndarray      # bool: in_bounds and count >= 1 (the range names real weights)
    num_weights: int       # weight records present


def weight_ranges(ctx, mesh: Mesh) -> WeightRanges:
    def compute() -> WeightRanges:
        v = mesh.verts
        s_raw, c_raw = v.col("start"), v.col("count")
        readable = np.isfinite(s_raw) & np.isfinite(c_raw)
        start, count = engine_ints(s_raw), engine_ints(c_raw)
        nw = len(mesh.weights)
        in_bounds = readable & (start >= 0) & (start + np.maximum(count, 0) <= nw)
        return WeightRanges(start, count, readable, in_bounds, in_bounds & (count >= 1), nw)

    return ctx.shared(("mesh.weight_ranges", mesh.index), compute)


def bias_sums(ctx, mesh: Mesh) -> np.ndarray:
    """Sum of the biases of each vert's weights (NaN where the range is not valid)."""

    def compute() -> np.ndarray:
        wr = weight_ranges(ctx, mesh)
        raw = mesh.weights.col("bias")
        unreadable = ~np.isfinite(raw)
        csum = np.concatenate(([0.0], np.cumsum(np.where(unreadable, 0.0, raw))))
        out = np.full(len(wr.start), np.nan)
        ok = wr.valid
        if unreadable.any():   # a range holding an unreadable bias has no meaningful sum
            bad = np.concatenate(([0], np.cumsum(unreadable)))
            ok = ok.copy()
            ok[ok] = bad[wr.start[ok] + wr.count[ok]] == bad[wr.start[ok]]
        s = wr.start[ok]
        out[ok] = csum[s + wr.count[ok]] - csum[s]
        return out

    return ctx.shared(("mesh.bias_sums", mesh.index), compute)


def tri_corners(ctx, mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """(corners int64 (tris, 3), readable bool (tris, 3)) of one mesh's triangles."""

    def compute():
        raw = mesh.tris.cols("v0", "v1", "v2")
        return engine_ints(raw), np.isfinite(raw)

    return ctx.shared(("mesh.tri_corners", mesh.index), compute)


def weight_joints(ctx, mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """(joint int64, readable bool) of one mesh's weights."""

    def compute():
        raw = mesh.weights.col("joint")
        return engine_ints(raw), np.isfinite(raw)

    return ctx.shared(("mesh.weight_joints", mesh.index), compute)


def meshes(ctx) -> list[Mesh]:
    return list(getattr(ctx.doc, "meshes", None) or [])


def missing(block, declared) -> bool:
    """Records of ``block`` are missing: the file ended (or a comment never closed) in it, or it
    holds fewer records than its count says. Rules that relate other records to these then stay
    quiet about what only restates that (the reader's or the count rule's diagnostic says it)."""
    from rules._shared.header import declared as engine_count
    n = engine_count(declared)
    return not block.complete or (n is not None and n > len(block))


def known_count(block, declared) -> int | None:
    """How many records ``block`` should hold: its count when records are missing, else the records;
    None when records are missing and the count is unknown (the file ended before it)."""
    from rules._shared.header import declared as engine_count
    n = engine_count(declared)
    if not missing(block, declared):
        return len(block)
    return max(len(block), n) if n is not None else None
