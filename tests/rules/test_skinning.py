"""rules/_shared/skinning.py: poses and vertices against hand-computed values, and the fast bounds
test against the naive reference (every vertex in every frame) on random pairs."""
from __future__ import annotations

import numpy as np
import pytest

from rules._shared import skinning as S

S45 = np.sin(np.pi / 4)


def test_w_convention_rotates_like_hamilton_with_negative_w():
    # stored (0, 0, sin45): engine w = +cos45 with its conjugate convention = Hamilton (0,0,s,-c),
    # a rotation of -90 degrees about z: x -> -y
    m = S.quat_matrix(np.array([0.0, 0.0, S45]))
    assert np.allclose(m @ [1, 0, 0], [0, -1, 0])
    assert np.allclose(S.quat_matrix(np.zeros(3)), np.eye(3))


def test_flag_bits_are_read_in_order_skipping_unset_bits():
    base = np.array([[1.0, 2.0, 3.0, 0.1, 0.2, 0.3]])
    frames = np.array([[9.0, 7.0, 8.0, 6.0]])
    # flags Ty | Qx | Qz = 2 + 8 + 32, start 1: Ty = frame[1], Qx = frame[2], Qz = frame[3]
    pose = S.local_poses(np.array([42]), np.array([1]), base, frames)
    assert pose[0, 0].tolist() == [1.0, 7.0, 3.0, 8.0, 0.2, 6.0]


def test_two_joint_chain_with_90_degree_rotations():
    # root at (0,0,10) rotated -90 deg about z; child 5 units along the root's local x, rotated -90 deg
    # about z again; a weight 2 units along the child's local x
    local = np.array([[[0, 0, 10, 0, 0, S45], [5, 0, 0, 0, 0, S45]]], dtype=float)
    r, t = S.model_poses(local, np.array([-1, 0]))
    assert np.allclose(t[0, 1], [0, -5, 10])                 # root x axis maps to -y
    assert np.allclose(r[0, 1] @ [1, 0, 0], [-1, 0, 0])      # -180 deg in total
    skin = S.MeshSkin(parents=np.array([-1, 0]), joint=np.array([1, 0]), bias=np.array([0.5, 0.5]),
                      offset=np.array([[2.0, 0, 0], [0, 0, 1.0]]), vptr=np.array([0, 2]), bind=np.zeros((1, 3)))
    v = S.skin_vertices(skin, r, t, np.array([0]), np.array([0]))[0]
    # weight 1: child (0,-5,10) + (-2,0,0) = (-2,-5,10); weight 0: root (0,0,10) + (0,0,1)
    assert np.allclose(v, 0.5 * np.array([-2, -5, 10]) + 0.5 * np.array([0, 0, 11]))


def test_non_unit_quaternion_skews_like_the_engine():
    m = S.quat_matrix(np.array([0.9, 0.9, 0.0]))           # |xyz|^2 = 1.62: w = -sqrt(0.62), not normalised
    w = -np.sqrt(0.62)
    assert np.isclose(m[0, 1], 2 * (0.81 - 0) ) and np.isclose(m[0, 2], 2 * (0.9 * w))
    assert not np.allclose(m @ m.T, np.eye(3))


def _random_pair(rng, nj=9, nv=600, k=3, nf=40, negative=False):
    parents = np.array([-1] + [int(rng.integers(0, j)) for j in range(1, nj)])
    cnt = rng.integers(1, k + 1, nv)
    nw = int(cnt.sum())
    bias = rng.uniform(0.05, 1, nw)
    if negative:
        bias[rng.random(nw) < 0.1] *= -1
    skin = S.MeshSkin(parents=parents, joint=rng.integers(0, nj, nw), bias=bias,
                      offset=rng.normal(0, 8, (nw, 3)), vptr=np.concatenate(([0], np.cumsum(cnt))),
                      bind=np.zeros((nv, 3)))
    skin.bind = rng.normal(0, 10, (nv, 3))
    # smooth motion, so frame groups are used too
    ph = np.linspace(0, 1, nf)[:, None, None]
    local = np.concatenate([rng.normal(0, 4, (1, nj, 3)) + ph * rng.normal(0, 0.5, (1, nj, 3)),
                            np.clip(rng.normal(0, 0.3, (1, nj, 3)) + ph * 0.05, -0.6, 0.6)], axis=2)
    local[:, 0, 0] += np.linspace(0, 30, nf)                  # root motion
    r, t = S.model_poses(local, parents)
    pos = np.stack([S.skin_vertices(skin, r, t, np.full(nv, f), np.arange(nv)) for f in range(nf)])
    bmin = pos.min(axis=1) + rng.uniform(-2.0, 2.5, (nf, 3))
    bmax = pos.max(axis=1) + rng.uniform(-2.5, 2.0, (nf, 3))
    return skin, r, t, bmin, bmax


@pytest.mark.parametrize("seed", range(6))
def test_fast_bounds_agree_with_naive(seed):
    rng = np.random.default_rng(seed)
    skin, r, t, bmin, bmax = _random_pair(rng, negative=seed % 3 == 2)
    tree = S.build_tree(skin)
    tol = [1.0, 0.0, 0.5][seed % 3]
    naive = S.bounds_excess_naive(skin, r, t, bmin, bmax)
    fast = S.bounds_excess(tree, r, t, bmin, bmax, tol)
    assert ((naive > tol) == (fast > tol)).all()
    sel = naive > tol
    assert sel.any()
    assert np.allclose(naive[sel], fast[sel], rtol=0, atol=1e-9)


def test_fast_bounds_with_tight_bounds_clear_everything():
    rng = np.random.default_rng(7)
    skin, r, t, _, _ = _random_pair(rng, nf=30)
    pos = np.stack([S.skin_vertices(skin, r, t, np.full(skin.nverts, f), np.arange(skin.nverts)) for f in range(30)])
    ex = S.bounds_excess(S.build_tree(skin), r, t, pos.min(axis=1), pos.max(axis=1), 1.0)
    assert not (ex > 1.0).any()
    # shrink one side of one frame
    bmax = pos.max(axis=1).copy()
    bmax[11, 2] -= 3.0
    ex = S.bounds_excess(S.build_tree(skin), r, t, pos.min(axis=1), bmax, 1.0)
    assert np.flatnonzero((ex > 1.0).any(axis=1)).tolist() == [11]
    assert np.isclose(ex[11, 5], 3.0)


def test_fast_bounds_when_every_vertex_is_outside_every_frame():
    """The worst case for the search (issue #9): tiny bounds, the whole mesh outside in every frame.
    The sampled lower bound prunes the search; the excess is still exact on every side."""
    rng = np.random.default_rng(11)
    skin, r, t, bmin, bmax = _random_pair(rng, nf=40)
    bmin, bmax = np.zeros_like(bmin), np.full_like(bmax, 0.001)
    naive = S.bounds_excess_naive(skin, r, t, bmin, bmax)
    fast = S.bounds_excess(S.build_tree(skin), r, t, bmin, bmax, 1.0)
    sel = naive > 1.0
    assert sel.mean() > 0.8 and ((fast > 1.0) == sel).all()
    assert np.allclose(naive[sel], fast[sel], rtol=0, atol=1e-9)


def test_repeated_frames_are_computed_once_with_the_same_result():
    """Frames with the same values and bounds share one computation; a repeated value with other
    bounds, and every distinct frame, still get their own excess."""
    rng = np.random.default_rng(5)
    skin, *_ = _random_pair(rng, nf=2)
    tree = S.build_tree(skin)
    nj = skin.parents.size
    flags = np.zeros(nj, np.int64)
    flags[0] = 1                                   # only the root's Tx is animated
    starts = np.zeros(nj, np.int64)
    base = np.concatenate([rng.normal(0, 4, (nj, 3)), np.clip(rng.normal(0, 0.3, (nj, 3)), -0.6, 0.6)], axis=1)
    base[0, :3] = 0
    values = np.array([0.0, 5.0, 0.0, 0.0, 9.0, 5.0, 0.0, 9.0, 0.0, 0.0])[:, None]
    bounds = np.tile([-3.0, -3.0, -3.0, 3.0, 3.0, 3.0], (values.shape[0], 1))
    bounds[8] = [-1, -1, -1, 1, 1, 1]              # the same pose as frame 0, other bounds
    pose = (flags, starts, base, values)
    got = S.frame_bounds_excess(tree, pose, skin.parents, bounds, 1.0, naive=True)
    one = [S.frame_bounds_excess(tree, (flags, starts, base, values[f:f + 1]), skin.parents, bounds[f:f + 1],
                                 1.0, naive=True)[0] for f in range(values.shape[0])]
    assert np.array_equal(got, np.array(one))
    assert not np.array_equal(got[8], got[0])
    first, back = S._distinct_frames(flags, starts, values, bounds, values.shape[0])
    assert first.tolist() == [0, 1, 4, 8] and back.tolist() == [0, 1, 0, 0, 2, 1, 0, 2, 3, 0]
