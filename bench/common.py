"""Shared bits of the benchmark: the generated files, and timing a child process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

BENCH_DIR = Path(__file__).resolve().parent
REPO = BENCH_DIR.parent
OUT_DIR = BENCH_DIR / "out"
@dataclass(frozen=True)
class Spec:
    name: str          # file name in bench/out
    big: bool          # best-of-N with the "big" N
    args: dict         # tests/generate.py make_mesh / make_anim keyword arguments ("kind" says which)
    note: str


SPECS = [
    # Doom 3's imp: 71 joints, ~1000 verts, ~1500 weights, ~0.2 MB.
    Spec("imp.md5mesh", False, {"kind": "mesh", "joints": 71, "meshes": 1, "verts": 1050, "weights_per_vert": 2,
                                "vary_weights": True, "seed": 1}, "imp-sized, the pre-commit case"),
    Spec("mesh10.md5mesh", False, {"kind": "mesh", "joints": 100, "meshes": 4, "verts": 10700,
                                   "weights_per_vert": 2, "vary_weights": False, "seed": 2}, "~10 MB md5mesh"),
    Spec("anim10.md5anim", False, {"kind": "anim", "joints": 100, "frames": 2330, "seed": 3}, "~10 MB md5anim"),
    Spec("mesh100.md5mesh", True, {"kind": "mesh", "joints": 100, "meshes": 4, "verts": 102500,
                                   "weights_per_vert": 2, "vary_weights": False, "seed": 2}, "~100 MB md5mesh"),
    Spec("anim100.md5anim", True, {"kind": "anim", "joints": 100, "frames": 23300, "seed": 3}, "~100 MB md5anim"),
]


def ensure_file(spec: Spec, out_dir: Path = OUT_DIR, python: str = sys.executable) -> Path:
    """Generate spec's file once with the project's own generator (tests/generate.py; no
    ../shared needed); regenerate when its arguments changed."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / spec.name
    stamp = out_dir / (spec.name + ".args")
    want = json.dumps(["tests/generate.py", spec.args], sort_keys=True)
    if path.exists() and stamp.exists() and stamp.read_text() == want:
        return path
    if str(REPO) not in sys.path:
        sys.path.insert(0, str(REPO))
    from tests.generate import make_anim, make_mesh
    kw = dict(spec.args)
    make = make_mesh if kw.pop("kind") == "mesh" else make_anim
    t0 = time.perf_counter()
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_bytes(make(**kw).data)
    os.replace(tmp, path)
    stamp.write_text(want)
    print(f"generated {path.name} ({path.stat().st_size / 1e6:.1f} MB) in {time.perf_counter() - t0:.1f} s",
          file=sys.stderr)
    return path


@dataclass
class Run:
    wall: float
    maxrss_mb: float   # peak RSS of this child, from wait4's rusage
    code: int
    stderr: str = ""
    cpu: float = 0.0   # user + system CPU seconds of the child (robust to a busy machine)


CHILD_ENV: dict | None = None   # None: inherit


def child_env(pyc_cache: bool = True) -> dict:
    """The children's environment. By default bytecode caching is on, into bench/out/pycache:
    a user's pip-installed md5lint has .pyc files, and PYTHONDONTWRITEBYTECODE=1 (set on this
    machine) would make every run recompile the repo's modules from source (~0.1 s)."""
    env = dict(os.environ)
    if pyc_cache:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(OUT_DIR / "pycache")
    return env


def loadavg() -> list[float] | None:
    try:
        return list(os.getloadavg())
    except OSError:
        return None


def run_once(cmd: list[str], stdout=subprocess.DEVNULL) -> Run:
    """Run cmd, wall time and the child's own peak RSS (os.wait4: per-child rusage)."""
    with tempfile.TemporaryFile() as err:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=stdout, stderr=err, env=CHILD_ENV)
        _, status, ru = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t0
        p.returncode = os.waitstatus_to_exitcode(status)  # reaped: keep Popen from waiting again
        err.seek(0)
        text = err.read().decode("utf-8", "replace")
    return Run(wall, ru.ru_maxrss / 1024.0, p.returncode, text[-4000:], ru.ru_utime + ru.ru_stime)


@dataclass
class Series:
    runs: list = field(default_factory=list)
    failed: str | None = None

    @property
    def walls(self):
        return sorted(r.wall for r in self.runs)

    @property
    def best(self):
        return self.walls[0] if self.runs else None

    @property
    def median(self):
        w = self.walls
        if not w:
            return None
        n = len(w)
        return w[n // 2] if n % 2 else (w[n // 2 - 1] + w[n // 2]) / 2

    @property
    def best_cpu(self):
        return min(r.cpu for r in self.runs) if self.runs else None

    @property
    def maxrss(self):
        return max(r.maxrss_mb for r in self.runs) if self.runs else None

    def as_dict(self):
        return {"best_s": self.best, "median_s": self.median, "walls_s": [r.wall for r in self.runs],
                "best_cpu_s": self.best_cpu, "cpus_s": [r.cpu for r in self.runs],
                "peak_rss_mb": self.maxrss, "exit_codes": [r.code for r in self.runs],
                "failed": self.failed}
