#!/usr/bin/env python3
"""Benchmark of bounds-do-not-contain-mesh (MD604): the fast exact test against the naive one.

Generates a mesh + anim pair with the project's generator (tests/generate.py, conservative bounds;
no ../shared needed), reads both, then times the rule's fast path over every frame and the naive reference
(every vertex in every frame) over a subset of frames, extrapolated to all frames. The two must
agree on the subset. Prints the numbers.

    python bench/bench_bounds.py                      # ~50 MB mesh + ~50 MB anim
    python bench/bench_bounds.py --mesh-mb 10 --anim-mb 10
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from rules.context import LintContext  # noqa: E402
from rules.pair import bounds_do_not_contain_mesh as rule  # noqa: E402
from rules._shared import skinning  # noqa: E402
from schemas.reader import read  # noqa: E402
from tests.generate import make_anim, make_mesh  # noqa: E402

MESH_BYTES_PER_VERT = 313      # about, with 3 weights per vertex
ANIM_BYTES_PER_FRAME = 3430    # about, with 71 joints


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mesh-mb", type=float, default=50.0)
    ap.add_argument("--anim-mb", type=float, default=50.0)
    ap.add_argument("--naive-frames", type=int, default=60, help="frames skinned naively (extrapolated)")
    ap.add_argument("--dir", help="work folder (default: a temporary one)")
    args = ap.parse_args(argv)
    work = Path(args.dir) if args.dir else Path(tempfile.mkdtemp(prefix="md5lint-bench-bounds-"))
    work.mkdir(parents=True, exist_ok=True)
    mesh, anim = work / "bench.md5mesh", work / "bench.md5anim"
    verts = max(100, int(args.mesh_mb * 1e6 / MESH_BYTES_PER_VERT))
    frames = max(2, int(args.anim_mb * 1e6 / ANIM_BYTES_PER_FRAME))
    t = time.perf_counter()
    gm = make_mesh(joints=71, verts=verts, weights_per_vert=3, seed=11)
    mesh.write_bytes(gm.data)
    g1 = time.perf_counter() - t
    t = time.perf_counter()
    anim.write_bytes(make_anim(gm, frames=frames, seed=11, bounds="conservative").data)
    g2 = time.perf_counter() - t
    print(f"generated {mesh.stat().st_size / 1e6:.1f} MB mesh ({verts} verts) in {g1:.1f} s, "
          f"{anim.stat().st_size / 1e6:.1f} MB anim ({frames} frames) in {g2:.1f} s")
    t = time.perf_counter()
    m = read(mesh.read_bytes(), "md5mesh")
    a = read(anim.read_bytes(), "md5anim")
    print(f"read both: {time.perf_counter() - t:.2f} s")
    ctx = LintContext(a, mesh=m, mesh_path=str(mesh))

    t = time.perf_counter()
    fast = rule.excess(ctx, 1.0)
    t_fast = time.perf_counter() - t
    print(f"fast (tree build + every frame): {t_fast:.2f} s; frames over tolerance: {int((fast > 1).any(axis=1).sum())}")

    n = min(args.naive_frames, frames)
    skin = skinning.mesh_skin(m)
    tree = skinning.build_tree(skin)
    flags, starts, base, mat = skinning.pose_arrays(a, skin.parents)
    t = time.perf_counter()
    naive = skinning.frame_bounds_excess(tree, (flags, starts, base, mat[:n]), skin.parents, a.bounds.values[:n],
                                         1.0, naive=True)
    t_naive_n = time.perf_counter() - t
    t_naive = t_naive_n / n * frames
    ok = ((naive > 1) == (fast[:n] > 1)).all() and np.allclose(naive[naive > 1], fast[:n][naive > 1], atol=1e-9)
    print(f"naive: {t_naive_n:.2f} s for {n} frames -> {t_naive:.1f} s extrapolated to {frames} frames")
    print(f"speed-up: {t_naive / t_fast:.1f}x; fast and naive agree on the subset: {bool(ok)}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
