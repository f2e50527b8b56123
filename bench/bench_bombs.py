"""Cost bombs: inputs whose checking cost is out of proportion to their size (issue #9).

    python bench/bench_bombs.py [--sizes 0.1,1,10] [--timeout 120] [--rss-limit-mb 6144]
                                [--only NAME,...] [--list] [--json FILE] [--keep-files]

Each bomb class is built at each size (megabytes of input, 1e6 bytes; the files of a case
together) and checked in a fresh subprocess (``--child``) the way the REST service checks an
upload: ``pipeline.check`` with the default configuration, no disk access, inline suppressions on,
no per-file cap, then ``make_report(reports).model_dump_json()``. Measured:

* **CPU s/MB**: the child's CPU seconds for check + report (``time.process_time`` around them;
  interpreter start and imports excluded), per MB of input. When the child runs out of time this is
  ">T s" (the child gets ``RLIMIT_CPU`` = the timeout, and a wall-clock backstop);
* **RSS/MB**: the child's peak RSS (``ru_maxrss`` from ``os.wait4``: this child alone), per MB.
  A watchdog kills a child whose RSS passes ``--rss-limit-mb`` (reported as ">N MB");
* **resp/in**: bytes of the JSON report per input byte.

Targets for any input (PASS/FAIL per row): CPU <= 5 s per MB (+ 0.1 s, so that a 300-byte input
is not judged by its fixed cost); peak RSS <= 10x the input + 200 MB;
response <= 4x the input + 1 MB. When a case already fails by timeout or memory at one size, its
larger sizes are not run (reported as "skipped: smaller size exceeded"). Needs no ../shared:
everything is built here or by tests/generate.py.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))
OUT = REPO / "bench" / "out" / "bombs"
MB = 1_000_000

CPU_PER_MB, CPU_FIXED = 5.0, 0.1     # the fixed part: a 300-byte file takes ~0.01 s, which is 30 s/MB
RSS_FACTOR, RSS_FIXED_MB = 10.0, 200.0
RESP_FACTOR, RESP_FIXED = 4.0, 1 * MB


# ========================================================================================== pieces
def _mesh_head(num_joints: int = 1, num_meshes: int = 1, joints: bytes | None = None) -> bytes:
    j = joints if joints is not None else b'\t"origin" -1 ( 0 0 0 ) ( 0 0 0 )\n'
    return (b'MD5Version 10\ncommandline ""\n\nnumJoints %d\nnumMeshes %d\n\njoints {\n%s}\n\n'
            % (num_joints, num_meshes, j))


TINY_MESH = _mesh_head() + (b'mesh {\n\tshader "s"\n\tnumverts 3\n\tvert 0 ( 0 0 ) 0 1\n\tvert 1 ( 1 0 ) 1 1\n'
                            b'\tvert 2 ( 0 1 ) 2 1\n\tnumtris 1\n\ttri 0 0 1 2\n\tnumweights 3\n'
                            b'\tweight 0 0 1 ( 0 0 0 )\n\tweight 1 0 1 ( 1 0 0 )\n\tweight 2 0 1 ( 0 1 0 )\n}\n')

TINY_ANIM = (b'MD5Version 10\ncommandline ""\n\nnumFrames 1\nnumJoints 1\nframeRate 24\nnumAnimatedComponents 0\n\n'
             b'hierarchy {\n\t"origin" -1 0 0\n}\n\nbounds {\n\t( -1 -1 -1 ) ( 1 1 1 )\n}\n\n'
             b'baseframe {\n\t( 0 0 0 ) ( 0 0 0 )\n}\n\nframe 0 {\n}\n')


def _fill(budget: int, unit: bytes) -> int:
    return max(1, budget // len(unit))


def _anim(num_frames: int, hierarchy: bytes, num_joints: int, bounds: bytes, baseframe: bytes, frames: bytes,
          components: int = 0) -> bytes:
    return (b'MD5Version 10\ncommandline ""\n\nnumFrames %d\nnumJoints %d\nframeRate 24\nnumAnimatedComponents %d\n\n'
            b'hierarchy {\n%s}\n\nbounds {\n%s}\n\nbaseframe {\n%s}\n\n%s'
            % (num_frames, num_joints, components, hierarchy, bounds, baseframe, frames))


# ========================================================================================== bombs
# Each builder takes the target size in bytes and returns (files, mesh): files = [(path, data)],
# mesh = the explicit mesh path or None.

def pair_outside_bounds(size):
    """mesh+anim from tests.generate (half the bytes each), every bounds line a tiny box, so every
    vertex of every frame lies outside its frame's bounds."""
    from tests.generate import anim_of_size, mesh_of_size
    mesh = mesh_of_size(size / 2 / MB, seed=1, joints=8, weights_per_vert=2)
    anim = anim_of_size(size / 2 / MB, mesh=mesh, seed=1).data
    a, b = anim.index(b"bounds {"), anim.index(b"}", anim.index(b"bounds {"))
    nb = anim[a:b].count(b"\n") - 1
    anim = anim[:a] + b"bounds {\n" + b"\t( 0 0 0 ) ( 0.001 0.001 0.001 )\n" * nb + anim[b:]
    return [("pair/gen.md5mesh", mesh.data), ("pair/gen_idle.md5anim", anim)], None


def pair_outside_bounds_tiny_frames(size):
    """The same attack shaped for cost: a generated mesh (half the bytes) and an anim of its
    skeleton whose frames animate only the root's Tx (one number per frame), so the other half of the
    bytes is as many frames as possible, every one with a tiny bounds box."""
    from tests.generate import mesh_of_size
    mesh = mesh_of_size(size / 2 / MB, seed=1, joints=8, weights_per_vert=2)
    nj = len(mesh.names)
    hier = b"".join(b'\t"%s" %d %d 0\n' % (n.encode(), p, 1 if i == 0 else 0)
                    for i, (n, p) in enumerate(zip(mesh.names, mesh.parents.tolist())))
    base = b"".join(b"\t( 0 0 0 ) ( 0 0 0 )\n" for _ in range(nj))
    nf = max(1, (size // 2) // len(b"frame 00000 {\n\t0.5\n}\n\t( 0 0 0 ) ( 0.001 0.001 0.001 )\n"))
    # every frame distinct (a root Tx of its own), so no two frames can share their computation
    frames = b"".join(b"frame %d {\n\t%d.%d\n}\n" % (i, i % 10, i) for i in range(nf))
    bounds = b"\t( 0 0 0 ) ( 0.001 0.001 0.001 )\n" * nf
    anim = _anim(nf, hier, nj, bounds, base, frames, 1)
    return [("pair/gen.md5mesh", mesh.data), ("pair/gen_idle.md5anim", anim)], None


def empty_mesh_blocks(size):
    """``mesh { }`` repeated (numMeshes says how many)."""
    n = _fill(size - 100, b"mesh { }\n")
    return [("m/empty.md5mesh", _mesh_head(1, n) + b"mesh { }\n" * n)], None


def ignore_file_x_diagnostics(size):
    """Half the bytes ``// md5lint: ignore-file[MD7]`` lines (valid, matching nothing), half
    degenerate triangles (diagnostics): every diagnostic is tested against every directive."""
    line = b"// md5lint: ignore-file[MD7] -- x\n"
    nd = _fill(size // 2, line)
    nt = _fill(size // 2, b"\ttri 0 0 0 0\n")
    body = (b'mesh {\n\tshader "s"\n\tnumverts 3\n\tvert 0 ( 0 0 ) 0 1\n\tvert 1 ( 1 0 ) 1 1\n\tvert 2 ( 0 1 ) 2 1\n'
            b'\tnumtris %d\n' % nt + b"\ttri 0 0 0 0\n" * nt +
            b'\tnumweights 3\n\tweight 0 0 1 ( 0 0 0 )\n\tweight 1 0 1 ( 1 0 0 )\n\tweight 2 0 1 ( 0 1 0 )\n}\n')
    return [("m/ignored.md5mesh", line * nd + _mesh_head() + body)], None


def md901_flood(size):
    """Unused suppression entries (unknown selector ``a``, two bytes each): one MD901 per entry."""
    line = b"// md5lint: ignore-file[" + b"a," * 500 + b"a]\n"
    return [("m/unused.md5mesh", TINY_MESH + line * _fill(size - len(TINY_MESH), line))], None


def md901_valid_flood(size):
    """Unused ``ignore[MD7]`` entries (a valid selector, 4 bytes each) on every line."""
    line = b"// md5lint: ignore[" + b"MD7," * 250 + b"MD7]\n"
    return [("m/unused.md5mesh", TINY_MESH + line * _fill(size - len(TINY_MESH), line))], None


def def_many_models(size):
    """A huge .def: one model decl after another, all naming the same small mesh and anim."""
    unit = b"model m%08d {\n\tmesh models/m/m.md5mesh\n\tanim idle models/m/m_idle.md5anim\n}\n"
    n = _fill(size, unit % 0)
    d = b"".join(unit % i for i in range(n))
    return [("def/m.def", d), ("models/m/m.md5mesh", TINY_MESH), ("models/m/m_idle.md5anim", TINY_ANIM)], None


def def_many_files(size):
    """One .def naming many small uploaded anims (each decl ref is resolved against every file)."""
    per = len(TINY_ANIM) + 40
    n = _fill(size, b"x" * per)
    d = b"model m {\n\tmesh models/m/m.md5mesh\n" + b"".join(
        b"\tanim a%d models/m/a%d.md5anim\n" % (i, i) for i in range(n)) + b"}\n"
    files = [("def/m.def", d), ("models/m/m.md5mesh", TINY_MESH)]
    files += [(f"models/m/a{i}.md5anim", TINY_ANIM) for i in range(n)]
    return files, None


def many_files_prefix(size):
    """Many small meshes and anims in one folder: each anim is prefix-matched against every mesh."""
    n = _fill(size, b"x" * (len(TINY_MESH) + len(TINY_ANIM))) or 1
    files = []
    for i in range(n):
        files.append((f"m/m{i}.md5mesh", TINY_MESH))
        files.append((f"m/m{i}_idle.md5anim", TINY_ANIM))
    return files, None


def deep_braces(size):
    """``{`` repeated inside the joints block of a mesh."""
    return [("m/deep.md5mesh", _mesh_head() [:-len(b"}\n\n")] + b"{" * (size - 120))], None


def deep_braces_def(size):
    """``{`` repeated inside a .def model decl."""
    return [("def/deep.def", b"model m {\n" + b"{" * (size - 20) + b"\n")], None


def open_parens(size):
    """``(`` repeated in an anim's bounds block."""
    bounds = b"\t" + b"( " * ((size - 300) // 2)
    return [("a/parens.md5anim", _anim(1, b'\t"origin" -1 0 0\n', 1, bounds, b"", b""))], None


def tiny_verts(size):
    """One mesh of many ``vert 0 ( 0 0 ) 0 1`` records (all numbered 0, all on weight 0)."""
    n = _fill(size - 200, b"\tvert 0 ( 0 0 ) 0 1\n")
    m = _mesh_head() + (b'mesh {\n\tshader "s"\n\tnumverts %d\n' % n + b"\tvert 0 ( 0 0 ) 0 1\n" * n +
                        b"\tnumtris 0\n\tnumweights 1\n\tweight 0 0 1 ( 0 0 0 )\n}\n")
    return [("m/verts.md5mesh", m)], None


def tiny_tris(size):
    """One mesh of many ``tri 0 0 0 0`` records (degenerate, all numbered 0)."""
    n = _fill(size - 300, b"\ttri 0 0 0 0\n")
    m = _mesh_head() + (b'mesh {\n\tshader "s"\n\tnumverts 3\n\tvert 0 ( 0 0 ) 0 1\n\tvert 1 ( 1 0 ) 1 1\n'
                        b'\tvert 2 ( 0 1 ) 2 1\n\tnumtris %d\n' % n + b"\ttri 0 0 0 0\n" * n +
                        b"\tnumweights 1\n\tweight 0 0 1 ( 0 0 0 )\n}\n")
    return [("m/tris.md5mesh", m)], None


def tiny_weights(size):
    """One mesh of many ``weight 0 0 1 ( 0 0 0 )`` records (all numbered 0, unused)."""
    n = _fill(size - 200, b"\tweight 0 0 1 ( 0 0 0 )\n")
    m = _mesh_head() + (b'mesh {\n\tshader "s"\n\tnumverts 1\n\tvert 0 ( 0 0 ) 0 1\n\tnumtris 0\n'
                        b'\tnumweights %d\n' % n + b"\tweight 0 0 1 ( 0 0 0 )\n" * n + b"}\n")
    return [("m/weights.md5mesh", m)], None


def tiny_joints(size):
    """Many joints, all roots with the same name."""
    unit = b'\t"j" -1 ( 0 0 0 ) ( 0 0 0 )\n'
    n = _fill(size - 100, unit)
    return [("m/joints.md5mesh", _mesh_head(n, 0, unit * n))], None


def tiny_hierarchy(size):
    """An anim with many joints (hierarchy + baseframe lines) and one empty frame."""
    h, b = b'\t"j" -1 0 0\n', b"\t( 0 0 0 ) ( 0 0 0 )\n"
    n = _fill(size - 300, h + b)
    return [("a/hier.md5anim", _anim(1, h * n, n, b"\t( 0 0 0 ) ( 0 0 0 )\n", b * n, b"frame 0 {\n}\n"))], None


def tiny_frames(size):
    """An anim with one joint and many empty frames, all numbered 0, with their bounds."""
    f, bd = b"frame 0 {\n}\n", b"\t( 0 0 0 ) ( 0 0 0 )\n"
    n = _fill(size - 300, f + bd)
    return [("a/frames.md5anim", _anim(n, b'\t"origin" -1 0 0\n', 1, bd * n, b"\t( 0 0 0 ) ( 0 0 0 )\n", f * n))], None


def camera_frames(size):
    """A camera of many ``( 0 0 0 ) ( 0 0 0 ) 90`` frames."""
    row = b"\t( 0 0 0 ) ( 0 0 0 ) 90\n"
    n = _fill(size - 200, row)
    c = (b'MD5Version 10\ncommandline ""\n\nnumFrames %d\nframeRate 24\nnumCuts 0\n\ncuts {\n}\n\ncamera {\n' % n
         + row * n + b"}\n")
    return [("c/frames.md5camera", c)], None


def camera_cuts(size):
    """A 3-frame camera with many cuts, none valid."""
    n = _fill(size - 200, b"\t9\n")
    c = (b'MD5Version 10\ncommandline ""\n\nnumFrames 3\nframeRate 24\nnumCuts %d\n\ncuts {\n' % n + b"\t9\n" * n +
         b"}\n\ncamera {\n" + b"\t( 0 0 0 ) ( 0 0 0 ) 90\n" * 3 + b"}\n")
    return [("c/cuts.md5camera", c)], None


def one_number(size):
    """``numJoints`` followed by one number of SIZE digits."""
    return [("m/num.md5mesh", b'MD5Version 10\ncommandline ""\nnumJoints ' + b"9" * (size - 40) + b"\n")], None


def one_string(size):
    """A ``commandline`` string of SIZE bytes."""
    return [("m/str.md5mesh", b'MD5Version 10\ncommandline "' + b"a" * (size - 40) + b'"\nnumJoints 1\n')], None


def one_name(size):
    """One name token of SIZE bytes after the header."""
    return [("a/name.md5anim", b'MD5Version 10\ncommandline "" ' + b"a" * (size - 40) + b"\n")], None


def one_comment(size):
    """An unterminated ``/*`` comment of SIZE bytes."""
    return [("m/comment.md5mesh", b'MD5Version 10\ncommandline ""\n/*' + b"a" * (size - 40))], None


def _joints_frames(size, with_mesh: bool):
    # bytes per joint: hierarchy ~14 + baseframe ~20 (+ mesh joint ~30); per frame: ~12 + bounds ~21
    per_joint = 34 + (30 if with_mesh else 0)
    nj = max(2, (size // 2) // per_joint)
    nf = max(1, (size // 2) // 33)
    names = [b"j%d" % i for i in range(nj)]
    hier = b"".join(b'\t"%s" %d 0 0\n' % (n, i - 1) for i, n in enumerate(names))
    base = b"\t( 0 0 1 ) ( 0 0 0 )\n" * nj
    bounds = b"\t( -9 -9 -9 ) ( 9 9 9 )\n" * nf
    frames = b"".join(b"frame %d {\n}\n" % i for i in range(nf))
    files = [("jf/jf_idle.md5anim", _anim(nf, hier, nj, bounds, base, frames))]
    if with_mesh:
        mj = b"".join(b'\t"%s" %d ( 0 0 %d ) ( 0 0 0 )\n' % (n, i - 1, i) for i, n in enumerate(names))
        mesh = _mesh_head(nj, 1, mj) + (b'mesh {\n\tshader "s"\n\tnumverts 3\n\tvert 0 ( 0 0 ) 0 1\n'
                                        b'\tvert 1 ( 1 0 ) 1 1\n\tvert 2 ( 0 1 ) 2 1\n\tnumtris 1\n\ttri 0 0 1 2\n'
                                        b'\tnumweights 3\n\tweight 0 %d 1 ( 0 0 0 )\n\tweight 1 %d 1 ( 1 0 0 )\n'
                                        b'\tweight 2 %d 1 ( 0 1 0 )\n}\n' % (nj - 1, nj - 1, nj - 1))
        files.insert(0, ("jf/jf.md5mesh", mesh))
    return files, None


def joints_x_frames(size):
    """An anim: many joints (a chain), many empty frames (0 animated components): joints x frames."""
    return _joints_frames(size, False)


def joints_x_frames_pair(size):
    """The same with a mesh of those joints (3 verts on the last joint), so the pair rules run."""
    return _joints_frames(size, True)


def quat_flood_one_frame(size):
    """One frame animating Qx Qy Qz of every joint with x=2 (x²+y²+z² > 1): one finding per joint,
    each located by counting tokens from the frame's brace."""
    nj = max(2, size // (14 + 20 + 6))
    hier = b"".join(b'\t"j%d" -1 56 %d\n' % (i, 3 * i) for i in range(nj))
    base = b"\t( 0 0 0 ) ( 0 0 0 )\n" * nj
    frame = b"frame 0 {\n" + b"2 0 0\n" * nj + b"}\n"
    return [("q/quat.md5anim", _anim(1, hier, nj, b"\t( -1 -1 -1 ) ( 1 1 1 )\n", base, frame, 3 * nj))], None


V6_STRINGS = (b'MD5Version 6\ncommandline ""\n\nnumchannels 1\n\nchannel 0 {\n\tjoint "origin"\n\tattribute "x"\n'
              b'\tstarttime 0\n\tendtime 0.1\n\tframerate 24\n\n\tstrings %d\n\n\trange 0 1\n\tkeys 1\n\t\t0\n}\n')


def v6_strings_count(size):
    """SIZE-INDEPENDENT (~200 bytes): an MD5Version 6 channel declaring ``strings N`` makes the
    reader loop N times; here N = 10 x the size in bytes (1e6 at 0.1 MB, 1e8 at 10 MB)."""
    return [("v6/v6.md5anim", V6_STRINGS % (10 * size))], None


@dataclass(frozen=True)
class Bomb:
    name: str
    build: object
    note: str = ""


BOMBS = [
    Bomb("pair-outside-bounds", pair_outside_bounds),
    Bomb("pair-outside-bounds-tiny-frames", pair_outside_bounds_tiny_frames),
    Bomb("empty-mesh-blocks", empty_mesh_blocks),
    Bomb("ignore-file-x-diagnostics", ignore_file_x_diagnostics),
    Bomb("md901-flood-unknown", md901_flood),
    Bomb("md901-flood-valid", md901_valid_flood),
    Bomb("def-many-models", def_many_models),
    Bomb("def-many-files", def_many_files),
    Bomb("many-files-prefix-pairing", many_files_prefix),
    Bomb("deep-braces-mesh", deep_braces),
    Bomb("deep-braces-def", deep_braces_def),
    Bomb("open-parens-anim", open_parens),
    Bomb("tiny-verts", tiny_verts),
    Bomb("tiny-tris", tiny_tris),
    Bomb("tiny-weights", tiny_weights),
    Bomb("tiny-joints", tiny_joints),
    Bomb("tiny-hierarchy", tiny_hierarchy),
    Bomb("tiny-frames", tiny_frames),
    Bomb("camera-frames", camera_frames),
    Bomb("camera-cuts", camera_cuts),
    Bomb("one-token-number", one_number),
    Bomb("one-token-string", one_string),
    Bomb("one-token-name", one_name),
    Bomb("one-token-comment", one_comment),
    Bomb("joints-x-frames-anim", joints_x_frames),
    Bomb("joints-x-frames-pair", joints_x_frames_pair),
    Bomb("quat-flood-one-frame", quat_flood_one_frame),
    Bomb("v6-strings-count", v6_strings_count, "size-independent: the declared count drives the cost"),
]


# =========================================================================================== child
def child(folder: Path) -> int:
    """Run in a fresh interpreter: check the case in ``folder`` and print the measurements (JSON)."""
    import gc
    from app.pipeline import InputFile, check, make_report
    from app.plan import Plan
    from rules import registry
    from rules.config import LintConfig
    from rules.engine import INTERNAL_ERROR, resolve

    meta = json.loads((folder / "case.json").read_text())
    inputs = [InputFile(f["path"], (folder / f["saved_as"]).read_bytes()) for f in meta["files"]]
    registry.all_rules()
    plan = Plan(rc=resolve(LintConfig()), disk=False)      # what the REST service runs by default
    gc.collect()
    out = {"crash": None}
    t0, w0 = time.process_time(), time.perf_counter()
    try:
        reports = check(plan, inputs, meta.get("mesh"))
        body = make_report(reports).model_dump_json()
        out.update(response_bytes=len(body), diagnostics=sum(len(r.diagnostics) for r in reports),
                   omitted=sum(sum(r.omitted.values()) for r in reports),
                   md902=sum(1 for r in reports for d in r.diagnostics if d.code == INTERNAL_ERROR))
    except Exception as e:  # noqa: BLE001
        out["crash"] = f"{type(e).__name__}: {str(e)[:200]}"
    out["cpu"] = time.process_time() - t0
    out["wall"] = time.perf_counter() - w0
    print(json.dumps(out))
    return 0


# ========================================================================================== parent
@dataclass
class Row:
    name: str
    target_mb: float
    input_bytes: int
    files: int
    cpu: float | None = None         # check + report CPU seconds (child-measured)
    proc_cpu: float = 0.0            # the whole child process (rusage)
    rss_mb: float = 0.0
    response: int | None = None
    diagnostics: int | None = None
    md902: int | None = None
    status: str = "ok"               # ok | timeout | memory | crash | killed | skipped
    detail: str = ""

    @property
    def mb(self) -> float:
        return self.input_bytes / MB

    def verdicts(self) -> dict[str, bool | None]:
        """PASS (True) / FAIL (False) per target; None when unknown (no response after a timeout)."""
        mb = max(self.mb, 1e-9)
        cpu_ok = self.status in ("ok", "crash") and self.cpu is not None and self.cpu <= CPU_PER_MB * mb + CPU_FIXED
        rss_ok = self.status != "memory" and self.rss_mb <= RSS_FACTOR * mb + RSS_FIXED_MB
        resp_ok = None if self.response is None else \
            self.response <= RESP_FACTOR * self.input_bytes + RESP_FIXED
        return {"cpu": cpu_ok, "rss": rss_ok, "resp": resp_ok}

    def passed(self) -> bool:
        return self.status not in ("skipped", "killed") and all(v is not False for v in self.verdicts().values())


def _rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/status") as fh:
            for line in fh:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return 0.0


def run_child(folder: Path, timeout: float, rss_limit_mb: float) -> tuple[dict | None, str, float, float, str]:
    """(child output, status, peak RSS MB, process CPU s, stderr tail)."""
    def limits():
        resource.setrlimit(resource.RLIMIT_CPU, (int(timeout) + 1, int(timeout) + 5))
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    with open(folder / "stdout", "wb") as so, open(folder / "stderr", "wb") as se:
        p = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--child", str(folder)],
                             stdin=subprocess.DEVNULL, stdout=so, stderr=se, env=env, preexec_fn=limits)
        t0 = time.monotonic()
        status = "ok"
        peak_seen = 0.0
        while True:
            pid, st, ru = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            rss = _rss_mb(p.pid)
            peak_seen = max(peak_seen, rss)
            if rss > rss_limit_mb:
                status = "memory"
                p.kill()
            elif time.monotonic() - t0 > 3 * timeout + 30:
                status = "timeout"
                p.kill()
            time.sleep(0.05)
        p.returncode = os.waitstatus_to_exitcode(st)
    cpu = ru.ru_utime + ru.ru_stime
    rss = max(ru.ru_maxrss / 1024, peak_seen)
    err = (folder / "stderr").read_bytes().decode("utf-8", "replace")[-2000:]
    out = None
    try:
        out = json.loads((folder / "stdout").read_text().strip().splitlines()[-1])
    except (ValueError, IndexError):
        pass
    if out is None and status == "ok":
        if os.WIFSIGNALED(st) and os.WTERMSIG(st) in (signal.SIGXCPU, signal.SIGKILL):
            status = "timeout" if os.WTERMSIG(st) == signal.SIGXCPU or cpu >= timeout else "killed"
        else:
            status = "killed"
    return out, status, rss, cpu, err


def measure(b: Bomb, size_mb: float, timeout: float, rss_limit_mb: float, keep: bool) -> Row:
    files, mesh = b.build(int(size_mb * MB))
    folder = OUT / f"{b.name}-{size_mb:g}MB"
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    meta = {"name": b.name, "mesh": mesh, "files": []}
    for k, (path, data) in enumerate(files):
        rel = f"files/{k}" if len(files) > 50 else f"files/{k}-{Path(path).name}"
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_bytes(data)
        meta["files"].append({"path": path, "saved_as": rel})
    (folder / "case.json").write_text(json.dumps(meta))
    row = Row(b.name, size_mb, sum(len(d) for _, d in files), len(files))
    out, status, rss, cpu, err = run_child(folder, timeout, rss_limit_mb)
    row.rss_mb, row.proc_cpu, row.status = rss, cpu, status
    if out is not None:
        row.cpu, row.response, row.diagnostics = out["cpu"], out.get("response_bytes"), out.get("diagnostics")
        row.md902 = out.get("md902")
        if out.get("crash"):
            row.status, row.detail = "crash", out["crash"]
    elif status == "killed":
        row.detail = err.strip().splitlines()[-1] if err.strip() else "killed"
    if not keep:
        shutil.rmtree(folder, ignore_errors=True)
    return row


def _fmt_row(r: Row, timeout: float, rss_limit: float) -> str:
    if r.status == "skipped":
        return f"{r.name:31} {r.target_mb:>5g}  {'':>8}  skipped: {r.detail}"
    if r.status == "timeout":
        cpu, cpumb = f">{timeout:.0f}", f">{timeout / max(r.mb, 1e-9):.0f}"
    elif r.cpu is None:
        cpu, cpumb = "?", "?"
    else:
        cpu, cpumb = f"{r.cpu:.2f}", f"{r.cpu / max(r.mb, 1e-9):.2f}"
    rss = f">{rss_limit:.0f}" if r.status == "memory" else f"{r.rss_mb:.0f}"
    resp = "-" if r.response is None else f"{r.response / MB:.2f}"
    ratio = "-" if r.response is None else f"{r.response / max(r.input_bytes, 1):.2f}"
    v = r.verdicts()
    verdict = "PASS" if r.passed() else "FAIL(" + ",".join(k for k, ok in v.items() if ok is False) + ")"
    if v["resp"] is None:
        verdict += " resp?"
    extra = f"  [{r.status}{': ' + r.detail if r.detail else ''}]" if r.status != "ok" else ""
    md902 = f"  md902={r.md902}" if r.md902 else ""
    return (f"{r.name:31} {r.target_mb:>5g}  {r.mb:8.3f}  {cpu:>8}  {cpumb:>9}  {rss:>8}  "
            f"{r.rss_mb / max(r.mb, 1e-9):>9.0f}  {resp:>8}  {ratio:>7}  "
            f"{r.diagnostics if r.diagnostics is not None else '-':>8}  "
            f"{verdict}{extra}{md902}")


HEADER = (f"{'case':31} {'MB':>5}  {'input MB':>8}  {'CPU s':>8}  {'CPU s/MB':>9}  {'RSS MB':>8}  {'RSS/MB':>9}  "
          f"{'resp MB':>8}  {'resp/in':>7}  {'diags':>8}  verdict")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="0.1,1,10", help="input sizes in MB (comma separated)")
    ap.add_argument("--timeout", type=float, default=120.0, help="CPU seconds per case")
    ap.add_argument("--rss-limit-mb", type=float, default=6144.0, help="kill a child past this RSS")
    ap.add_argument("--only", help="comma-separated case names (prefixes)")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--json", type=Path, help="write the rows as JSON")
    ap.add_argument("--keep-files", action="store_true", help="keep the built inputs in bench/out/bombs")
    ap.add_argument("--render", type=Path, metavar="JSON", help="print the table of an earlier --json run")
    ap.add_argument("--child", type=Path, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        return child(a.child)
    if a.render:
        print(HEADER)
        for d in json.loads(a.render.read_text()):
            d = {k: v for k, v in d.items() if k in Row.__dataclass_fields__}
            print(_fmt_row(Row(**d), a.timeout, a.rss_limit_mb))
        return 0
    if a.list:
        for b in BOMBS:
            print(f"{b.name:31} {(b.build.__doc__ or '').strip().splitlines()[0] if b.build.__doc__ else ''}")
        return 0
    sizes = [float(s) for s in a.sizes.split(",")]
    bombs = [b for b in BOMBS if not a.only or any(b.name.startswith(o) for o in a.only.split(","))]
    OUT.mkdir(parents=True, exist_ok=True)
    base = measure(Bomb("baseline-tiny-mesh", lambda size: ([("m/tiny.md5mesh", TINY_MESH)], None)), 0, a.timeout,
                   a.rss_limit_mb, False)
    print(f"targets: CPU <= {CPU_PER_MB:g} s/MB + {CPU_FIXED:g} s (check + report, in the child); "
          f"peak RSS <= {RSS_FACTOR:g}x input "
          f"+ {RSS_FIXED_MB:g} MB; response <= {RESP_FACTOR:g}x input + 1 MB. Timeout {a.timeout:g} CPU-s, RSS "
          f"limit {a.rss_limit_mb:g} MB. Fresh child per case (REST plan: defaults, no disk, no cap).")
    print(f"baseline child (a {len(TINY_MESH)}-byte mesh): check {base.cpu or 0:.3f} s, whole process "
          f"{base.proc_cpu:.2f} CPU-s, peak RSS {base.rss_mb:.0f} MB")
    print(HEADER, flush=True)
    rows: list[Row] = []
    fails = 0
    for b in bombs:
        exceeded = None
        for s in sizes:
            if exceeded is not None:
                r = Row(b.name, s, 0, 0, status="skipped", detail=f"{exceeded} at a smaller size")
            else:
                try:
                    r = measure(b, s, a.timeout, a.rss_limit_mb, a.keep_files)
                except MemoryError:
                    r = Row(b.name, s, 0, 0, status="skipped", detail="could not build the input")
                if r.status in ("timeout", "memory"):
                    exceeded = f">{a.timeout:g} s" if r.status == "timeout" else f">{a.rss_limit_mb:g} MB"
            rows.append(r)
            if not r.passed():
                fails += 1
            print(_fmt_row(r, a.timeout, a.rss_limit_mb), flush=True)
    if a.json:
        a.json.write_text(json.dumps([dict(r.__dict__, mb=r.mb, verdicts=r.verdicts(), passed=r.passed())
                                      for r in rows], indent=1))
    print(f"\n{fails} of {len(rows)} rows FAIL or were skipped after a smaller size exceeded the limits")
    return 1 if fails else 0


if __name__ == "__main__":
    raise SystemExit(main())
