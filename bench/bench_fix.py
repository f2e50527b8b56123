#!/usr/bin/env python3
"""Benchmark of ``md5lint check --fix`` against ``md5lint check`` on a ~100 MB mesh + anim pair.

The pair is made by tests/generate.py (no ../shared needed): ``mesh_of_size`` and ``anim_of_size``
with conservative bounds, then 1% of the frames get one bounds side 2 units inside the mesh skinned
with the frame's pose (bounds-do-not-contain-mesh on each; its fix moves those sides out to the
mesh). The files are cached in bench/out/fix/ (regenerated when the arguments change).

(Bounds far too small make the check itself slow, not the fix: with a side a third of the box
inside on 1% of the frames, ``md5lint check`` takes ~130 s instead of ~10 s, in MD604's exact test,
and ``--fix`` about the same (``--inside`` sets the amount).)

Each round runs, one after the other, as whole processes (interpreter start, imports, output):

* ``md5lint check FOLDER`` (exit 0: the findings are warnings);
* ``md5lint check --fix FOLDER`` on a fresh copy of the planted files (the copy is not timed).

Best of N wall times (and the children's CPU seconds), the ratio fix/check (target <= 2.0), and a
verification that the fixed folder is clean and the mesh untouched.

    .venv/bin/python bench/bench_fix.py                  # ~50 MB + ~50 MB, best of 3
    .venv/bin/python bench/bench_fix.py --mesh-mb 10 --anim-mb 10 --runs 5
"""
from __future__ import annotations

import argparse
import json
import os
import random
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

BENCH = Path(__file__).resolve().parent
ROOT = BENCH.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(BENCH))

import common  # noqa: E402

TARGET = 2.0


def shrink(data: bytes, mesh, anim, fraction: float, seed: int, inside: float) -> tuple[bytes, int]:
    """``fraction`` of the frames with one bounds side set ``inside`` units inside the mesh skinned with
    that frame's pose (tests.generate.skin_frames, exact, in the engine's frame): bounds slightly too
    small, as an exporter that rounds inwards or skips a vertex writes them."""
    from tests.generate import skin_frames
    nl = b"\r\n" if b"\r\n" in data[:4096] else b"\n"
    start = data.index(b"bounds {" + nl) + len(b"bounds {" + nl)
    end = data.index(b"}", start)
    lines = data[start:end].split(nl)
    rng = random.Random(seed)
    picked = sorted(rng.sample(range(anim.num_frames), max(1, int(anim.num_frames * fraction))))
    lo, hi = skin_frames(mesh, anim.pose[picked], engine_baseframe=anim.baseframe)
    num = re.compile(rb"-?\d+(?:\.\d+)?")
    for n, k in enumerate(picked):
        toks = re.split(rb"(\s+)", lines[k])
        nums = [j for j, t in enumerate(toks) if num.fullmatch(t)]
        side = rng.randrange(6)
        axis = side % 3
        v = lo[n, axis] + inside if side < 3 else hi[n, axis] - inside
        toks[nums[side]] = b"%.4f" % v
        lines[k] = b"".join(toks)
    return data[:start] + nl.join(lines) + data[end:], len(picked)


def make_pair(folder: Path, mesh_mb: float, anim_mb: float, fraction: float, seed: int, inside: float) -> dict:
    folder.mkdir(parents=True, exist_ok=True)
    stamp = folder / "args.json"
    want = {"mesh_mb": mesh_mb, "anim_mb": anim_mb, "fraction": fraction, "seed": seed, "inside": inside, "v": 2}
    mesh, anim = folder / "bench.md5mesh", folder / "bench_idle.md5anim"
    if stamp.exists() and json.loads(stamp.read_text()).get("args") == want and mesh.exists() and anim.exists():
        return json.loads(stamp.read_text())
    from tests.generate import anim_of_size, mesh_of_size
    t0 = time.perf_counter()
    m = mesh_of_size(mesh_mb, seed=seed)
    a = anim_of_size(anim_mb, m, seed=seed, bounds="conservative")
    planted, n = shrink(a.data, m, a, fraction, seed, inside)
    mesh.write_bytes(m.data)
    anim.write_bytes(planted)
    info = {"args": want, "frames": a.num_frames, "shrunk_frames": n, "verts": int(sum(s.bind.shape[0] for s in m.meshes)),
            "joints": m.num_joints, "generate_s": round(time.perf_counter() - t0, 1)}
    stamp.write_text(json.dumps(info))
    return info


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mesh-mb", type=float, default=50.0)
    ap.add_argument("--anim-mb", type=float, default=50.0)
    ap.add_argument("--fraction", type=float, default=0.01, help="frames whose bounds are shrunk")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--inside", type=float, default=2.0,
                    help="units the shrunk side lies inside the skinned mesh (MD604's tolerance is 1)")
    ap.add_argument("--json", help="also write the results here")
    args = ap.parse_args(argv)
    exe = str(Path(sys.executable).parent / "md5lint")
    src = common.OUT_DIR / "fix" / "planted"
    info = make_pair(src, args.mesh_mb, args.anim_mb, args.fraction, args.seed, args.inside)
    sizes = {p.name: p.stat().st_size for p in sorted(src.glob("bench*"))}
    print(f"pair: {', '.join(f'{n} {s / 1e6:.1f} MB' for n, s in sizes.items())} "
          f"({info['verts']:,} verts, {info['frames']:,} frames, {info['shrunk_frames']:,} with a shrunk side)")
    common.CHILD_ENV = common.child_env()
    work = common.OUT_DIR / "fix" / "work"
    checked = common.OUT_DIR / "fix" / "checked"

    def fresh(folder: Path) -> None:
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir(parents=True)
        for p in src.glob("bench*"):
            shutil.copyfile(p, folder / p.name)

    fresh(checked)
    load = [common.loadavg()]
    check_runs, fix_runs = common.Series(), common.Series()
    for k in range(args.runs + 1):          # the first round warms the page cache and .pyc files
        r = common.run_once([exe, "check", str(checked)])
        if r.code not in (0, 1):
            print(f"check failed (exit {r.code}): {r.stderr[-2000:]}")
            return 2
        fresh(work)
        f = common.run_once([exe, "check", "--fix", str(work)])
        if f.code != 0:
            print(f"check --fix failed (exit {f.code}): {f.stderr[-2000:]}")
            return 2
        if k:
            check_runs.runs.append(r)
            fix_runs.runs.append(f)
        print(f"  round {k}{' (warm-up)' if not k else ''}: check {r.wall:.2f} s, fix {f.wall:.2f} s", flush=True)
    load.append(common.loadavg())
    verify = subprocess.run([exe, "check", "--format", "json", str(work)], capture_output=True, text=True)
    report = json.loads(verify.stdout)
    clean = verify.returncode == 0 and report["summary"] == {"files": 2, "errors": 0, "warnings": 0, "infos": 0}
    mesh_same = (work / "bench.md5mesh").read_bytes() == (src / "bench.md5mesh").read_bytes()
    ratio = fix_runs.best / check_runs.best
    cpu_ratio = fix_runs.best_cpu / check_runs.best_cpu
    print(f"md5lint check       best {check_runs.best:.2f} s (median {check_runs.median:.2f}), "
          f"CPU {check_runs.best_cpu:.2f} s, peak RSS {check_runs.maxrss:.0f} MB")
    print(f"md5lint check --fix best {fix_runs.best:.2f} s (median {fix_runs.median:.2f}), "
          f"CPU {fix_runs.best_cpu:.2f} s, peak RSS {fix_runs.maxrss:.0f} MB")
    print(f"ratio fix/check: {ratio:.2f}x wall, {cpu_ratio:.2f}x CPU (target <= {TARGET}x): "
          f"{'PASS' if ratio <= TARGET else 'FAIL'}")
    print(f"fixed folder clean: {clean}; mesh untouched: {mesh_same}; load average {load[0]} -> {load[1]}"
          + ("  (busy machine: times inflated)" if load[1] and load[1][0] > 1.5 else ""))
    if args.json:
        Path(args.json).write_text(json.dumps({
            "sizes": sizes, "info": info, "check": check_runs.as_dict(), "fix": fix_runs.as_dict(),
            "ratio": ratio, "cpu_ratio": cpu_ratio, "clean": clean, "mesh_untouched": mesh_same,
            "load": load}, indent=1))
    shutil.rmtree(work, ignore_errors=True)
    return 0 if clean and mesh_same else 1


if __name__ == "__main__":
    sys.exit(main())
