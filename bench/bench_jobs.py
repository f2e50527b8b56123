#!/usr/bin/env python3
"""Many small files: one serial process, one parallel process, and one process per file.

    python bench/bench_jobs.py [--files 2000] [--jobs N] [--per-file-concurrency N] [--keep]

Generates FILES small md5mesh/md5anim files (a few KB each; folders of 2 meshes + 8 anims, so
pairing groups are realistic) in a temporary folder, then times, in the same run:

  serial     `md5lint check --jobs 1 --format json DIR`           (one process)
  parallel   `md5lint check --jobs N --format json DIR`           (one process, N workers)
  per-file   `md5lint check --format json FILE` once per file      (what a naive hook does),
             run with N at a time like pre-commit's xargs would

and prints the times and the ratios. It also checks that serial and parallel JSON are identical.
"""
from __future__ import annotations

import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def mesh_text(nverts: int, seed: int) -> str:
    lines = ['MD5Version 10', 'commandline ""', '', 'numJoints 2', 'numMeshes 1', '', 'joints {',
             '\t"origin" -1 ( 0 0 0 ) ( 0 0 0 )', '\t"body" 0 ( 0 0 1 ) ( 0 0 0 )', '}', '',
             'mesh {', '\tshader "models/bench"', f'\tnumverts {nverts}']
    for i in range(nverts):
        lines.append(f"\tvert {i} ( {i / nverts:.4f} {(i * 7 % nverts) / nverts:.4f} ) {i} 1")
    ntris = nverts - 2
    lines.append(f"\tnumtris {ntris}")
    for i in range(ntris):
        c = i if (i + seed) % 97 else i + 1    # a few degenerate triangles (info)
        lines.append(f"\ttri {i} {i} {c + 1} {i + 2}")
    lines.append(f"\tnumweights {nverts}")
    for i in range(nverts):
        joint = 5 if (i == 3 and seed % 10 == 0) else i % 2   # some files have an error
        lines.append(f"\tweight {i} {joint} 1 ( {math.sin(i):.5f} {math.cos(i):.5f} {i * 0.01:.5f} )")
    lines += ["}", ""]
    return "\n".join(lines)


def anim_text(frames: int) -> str:
    lines = ['MD5Version 10', 'commandline ""', '', f'numFrames {frames}', 'numJoints 2',
             'frameRate 24', 'numAnimatedComponents 6', '', 'hierarchy {', '\t"origin" -1 7 0',
             '\t"body" 0 56 3', '}', '', 'bounds {']
    lines += ["\t( -1 -1 -1 ) ( 1 1 1 )"] * frames
    lines += ['}', '', 'baseframe {', '\t( 0 0 0 ) ( 0 0 0 )', '\t( 0 0 1 ) ( 0 0 0 )', '}', '']
    for f in range(frames):
        lines += [f"frame {f} {{", f"\t{f * 0.1:.4f} 0 0 0 0 {0.01 * f:.4f}", "}", ""]
    return "\n".join(lines)


def generate(root: Path, n: int) -> list[Path]:
    files = []
    for i in range(n):
        folder = root / f"model{i // 10:04d}"
        folder.mkdir(parents=True, exist_ok=True)
        if i % 10 < 2:
            p = folder / f"mesh{i % 10}.md5mesh"
            p.write_text(mesh_text(60 + i % 40, i))
        else:
            p = folder / f"anim{i % 10}.md5anim"
            p.write_text(anim_text(20 + i % 15))
        files.append(p)
    return files


def md5lint_cmd() -> list[str]:
    exe = Path(sys.executable).parent / "md5lint"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "app.cli"]


def timed(cmd, cwd) -> tuple[float, subprocess.CompletedProcess]:
    t = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    dt = time.perf_counter() - t
    if r.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr[-2000:]}")
    return dt, r


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--files", type=int, default=2000)
    ap.add_argument("--jobs", type=int, default=len(os.sched_getaffinity(0)))
    ap.add_argument("--per-file-concurrency", type=int, default=None,
                    help="processes at a time in the per-file run (default: --jobs)")
    ap.add_argument("--keep", action="store_true", help="keep the generated folder")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="md5lint-bench-jobs-"))
    try:
        files = generate(tmp / "models", args.files)
        size = sum(p.stat().st_size for p in files)
        print(f"{len(files)} files, {size / 1e6:.1f} MB, in {tmp / 'models'}; {args.jobs} jobs")
        base = md5lint_cmd()
        env_cwd = tmp
        t_serial, r1 = timed([*base, "check", "--jobs", "1", "--format", "json", "models"], env_cwd)
        print(f"serial    --jobs 1        {t_serial:8.2f} s")
        t_par, r2 = timed([*base, "check", "--jobs", str(args.jobs), "--format", "json", "models"], env_cwd)
        print(f"parallel  --jobs {args.jobs:<8} {t_par:8.2f} s")
        if r1.stdout != r2.stdout:
            print("WARNING: serial and parallel JSON differ", file=sys.stderr)
        conc = args.per_file_concurrency or args.jobs
        rel = [str(p.relative_to(tmp)) for p in files]
        t = time.perf_counter()
        with ThreadPoolExecutor(conc) as ex:
            list(ex.map(lambda f: timed([*base, "check", "--format", "json", f], env_cwd), rel))
        t_each = time.perf_counter() - t
        print(f"per-file  {len(files)} processes ({conc} at a time) {t_each:8.2f} s")
        print()
        print(f"serial / parallel      {t_serial / t_par:6.2f}x")
        print(f"per-file / serial      {t_each / t_serial:6.2f}x")
        print(f"per-file / parallel    {t_each / t_par:6.2f}x")
        print(f"identical output (serial vs parallel): {r1.stdout == r2.stdout}")
    finally:
        if args.keep:
            print(f"kept {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
