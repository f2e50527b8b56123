"""Shared bits of the fix tests (issue #12): the CLI in-process, valid files from tests.generate, single
fixable defects planted into them (``MUTANTS``), and comparisons of files (tokens, parsed values)."""
from __future__ import annotations

import difflib
import io
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import pytest

from tests.generate import make_anim, make_mesh

REPO = Path(__file__).resolve().parents[2]


# ---- the CLI, in-process ---------------------------------------------------------------------
@dataclass
class Ran:
    code: int
    out: str
    err: str
    out_bytes: bytes


class _Stdin:
    def __init__(self, data: bytes):
        self.buffer = io.BytesIO(data)


@pytest.fixture
def cli(capsysbinary, monkeypatch):
    """``cli(*args, stdin=b"...")``: ``app.cli.main([...])`` with stdout/stderr captured."""
    from app.cli import main

    def run(*args, stdin: bytes | None = None, cwd: Path | None = None) -> Ran:
        if cwd is not None:
            monkeypatch.chdir(cwd)
        if stdin is not None:
            monkeypatch.setattr(sys, "stdin", _Stdin(stdin))
        code = main([str(a) for a in args])
        got = capsysbinary.readouterr()
        return Ran(code, got.out.decode("utf-8", "replace"), got.err.decode("utf-8", "replace"), got.out)
    return run


# ---- valid files -----------------------------------------------------------------------------
def small_mesh(seed: int = 1, crlf: bool = False, **kw):
    kw.setdefault("joints", 8)
    kw.setdefault("verts", 40)
    return make_mesh(seed=seed, crlf=crlf, **kw)


def small_pair(seed: int = 1, crlf: bool = False, frames: int = 6, verts: int = 40):
    m = small_mesh(seed, crlf, verts=verts)
    return m, make_anim(m, frames=frames, seed=seed, crlf=crlf)


def write(folder: Path, files: dict[str, bytes]) -> dict[str, Path]:
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for name, data in files.items():
        p = folder / name
        p.write_bytes(data)
        out[name] = p
    return out


# ---- planting one defect -----------------------------------------------------------------------
class Text:
    """A generated file as lines (without their line endings), written back with the file's own."""

    def __init__(self, data: bytes):
        self.nl = b"\r\n" if b"\r\n" in data else b"\n"
        self.lines = data.split(self.nl)

    def bytes(self) -> bytes:
        return self.nl.join(self.lines)

    def find(self, pattern: bytes, start: int = 0) -> int:
        rx = re.compile(pattern)
        return next(i for i in range(start, len(self.lines)) if rx.search(self.lines[i]))

    def all(self, pattern: bytes) -> list[int]:
        rx = re.compile(pattern)
        return [i for i, x in enumerate(self.lines) if rx.search(x)]

    def sub(self, i: int, pattern: bytes, repl, count: int = 1) -> None:
        new = re.sub(pattern, repl, self.lines[i], count=count)
        assert new != self.lines[i], (pattern, self.lines[i])
        self.lines[i] = new


def _fields(line: bytes) -> list[bytes]:
    return line.split()


def _count(data: bytes, key: bytes, delta: int) -> bytes:
    t = Text(data)
    i = t.find(rb"^\s*" + key + rb" \d+")
    t.sub(i, key + rb" (\d+)", lambda m: key + b" " + str(int(m.group(1)) + delta).encode())
    return t.bytes()


def _renumber(data: bytes, keyword: bytes, k: int, to: int) -> bytes:
    t = Text(data)
    i = t.all(rb"^\s*" + keyword + rb" \d+")[k]
    t.sub(i, keyword + rb" \d+", keyword + b" " + str(to).encode())
    return t.bytes()


def _frame_number(data: bytes, k: int, to: int) -> bytes:
    t = Text(data)
    i = t.all(rb"^frame \d+ \{")[k]
    t.sub(i, rb"^frame \d+", b"frame " + str(to).encode())
    return t.bytes()


def _octal(data: bytes, keyword: bytes, k: int, field: int) -> bytes:
    """Field ``field`` of the k-th ``keyword`` record written in octal with a leading 0 (the value
    the engine reads is unchanged)."""
    t = Text(data)
    i = t.all(rb"^\s*" + keyword + rb" ")[k]
    line = t.lines[i]
    toks = re.split(rb"(\s+)", line)
    words = [j for j, x in enumerate(toks) if x and not x.isspace()]
    j = words[field]
    v = int(toks[j])
    toks[j] = b"0" + format(v, "o").encode()
    t.lines[i] = b"".join(toks)
    return t.bytes()


def _bounds_line(t: Text, frame: int) -> int:
    return t.find(rb"^bounds \{") + 1 + frame


def _box(line: bytes) -> tuple[list[bytes], list[int]]:
    """A bounds line as tokens (whitespace kept) and the positions of its six numbers."""
    toks = re.split(rb"(\s+)", line)
    nums = [j for j, x in enumerate(toks) if re.fullmatch(rb"-?\d+(?:\.\d+)?", x)]
    assert len(nums) == 6, line
    return toks, nums


def _invert_bounds(data: bytes, frame: int, axis: int) -> bytes:
    t = Text(data)
    i = _bounds_line(t, frame)
    toks, nums = _box(t.lines[i])
    a, b = nums[axis], nums[3 + axis]
    toks[a], toks[b] = toks[b], toks[a]
    t.lines[i] = b"".join(toks)
    return t.bytes()


def _shrink_bounds(data: bytes, frame: int, side: int, by: float = 0.6) -> bytes:
    """bounds[frame]'s ``side`` (0-2: min x y z, 3-5: max) moved inwards by ``by`` of the box's
    extent on that axis (the mesh no longer fits: bounds-do-not-contain-mesh; the box stays a box)."""
    t = Text(data)
    i = _bounds_line(t, frame)
    toks, nums = _box(t.lines[i])
    axis = side % 3
    extent = float(toks[nums[3 + axis]]) - float(toks[nums[axis]])
    v = float(toks[nums[side]]) + (by * extent if side < 3 else -by * extent)
    toks[nums[side]] = b"%.4f" % v
    t.lines[i] = b"".join(toks)
    return t.bytes()


def _weights(t: Text) -> list[int]:
    return t.all(rb"^\s*weight \d+ ")


def _verts(t: Text) -> list[int]:
    return t.all(rb"^\s*vert \d+ ")


def _zero_weight(data: bytes, vert: int) -> bytes:
    """A weight of bias 0 inserted after vert ``vert``'s weights, its count grown by one, every later
    weight index, vert start and numweights shifted: weight-bias-out-of-range (its safe fix)."""
    t = Text(data)
    vlines, wlines = _verts(t), _weights(t)
    f = _fields(t.lines[vlines[vert]])
    start, count = int(f[6]), int(f[7])
    used = {int(_fields(t.lines[wlines[w]])[2]) for w in range(start, start + count)}
    joint = next(j for j in range(1000) if j not in used)
    at = start + count
    indent = re.match(rb"^\s*", t.lines[wlines[0]]).group(0)
    for w in range(at, len(wlines)):
        t.sub(wlines[w], rb"weight \d+", b"weight " + str(w + 1).encode())
    for v in range(len(vlines)):
        fv = _fields(t.lines[vlines[v]])
        s, c = int(fv[6]), int(fv[7])
        if v == vert:
            t.sub(vlines[v], rb"\) \d+ \d+$", b") " + str(s).encode() + b" " + str(c + 1).encode())
        elif s >= at:
            t.sub(vlines[v], rb"\) \d+ \d+$", b") " + str(s + 1).encode() + b" " + str(c).encode())
    new = indent + b"weight " + str(at).encode() + b" " + str(joint).encode() + b" 0 ( 0 0 0 )"
    t.lines.insert(wlines[at] if at < len(wlines) else wlines[-1] + 1, new)
    return _count(t.bytes(), b"numweights", 1)


def _unused_weight(data: bytes) -> bytes:
    t = Text(data)
    wl = _weights(t)
    indent = re.match(rb"^\s*", t.lines[wl[0]]).group(0)
    t.lines.insert(wl[-1] + 1, indent + b"weight " + str(len(wl)).encode() + b" 0 1 ( 1 2 3 )")
    return _count(t.bytes(), b"numweights", 1)


def _degenerate_tri(data: bytes) -> bytes:
    t = Text(data)
    tl = t.all(rb"^\s*tri \d+ ")
    f = _fields(t.lines[tl[-1]])
    indent = re.match(rb"^\s*", t.lines[tl[0]]).group(0)
    t.lines.insert(tl[-1] + 1, indent + b"tri " + str(len(tl)).encode() + b" " + f[2] + b" " + f[2] + b" " + f[3])
    return _count(t.bytes(), b"numtris", 1)


def _no_commandline(data: bytes) -> bytes:
    t = Text(data)
    del t.lines[t.find(rb"^commandline ")]
    return t.bytes()


@dataclass(frozen=True)
class Mutant:
    name: str
    target: str                        # md5mesh, md5anim or pair (the anim mutated, with its mesh)
    plant: Callable[[bytes], bytes]
    rules: tuple[str, ...]             # what the mutant triggers (codes)
    unsafe: bool = False               # its fix is unsafe
    exact: bool = True                 # the fix gives the original bytes back
    fixed: tuple[str, ...] = ()        # values that differ from the original after the fix (not exact)


MUTANTS = [
    Mutant("numverts-high", "md5mesh", lambda d: _count(d, b"numverts", 3), ("MD203",)),
    Mutant("numverts-low", "md5mesh", lambda d: _count(d, b"numverts", -2), ("MD203",)),
    Mutant("numtris-high", "md5mesh", lambda d: _count(d, b"numtris", 1), ("MD204",)),
    Mutant("numweights-low", "md5mesh", lambda d: _count(d, b"numweights", -1), ("MD205",)),
    Mutant("numjoints-high", "md5mesh", lambda d: _count(d, b"numJoints", 1), ("MD201",)),
    Mutant("nummeshes-high", "md5mesh", lambda d: _count(d, b"numMeshes", 1), ("MD202",)),
    Mutant("numframes-high", "md5anim", lambda d: _count(d, b"numFrames", 1), ("MD210",)),
    Mutant("numframes-low", "md5anim", lambda d: _count(d, b"numFrames", -1), ("MD210",), unsafe=True),
    Mutant("numanimatedcomponents", "md5anim", lambda d: _count(d, b"numAnimatedComponents", 2), ("MD212",)),
    Mutant("vert-misnumbered", "md5mesh", lambda d: _renumber(d, b"vert", 5, 17), ("MD206",)),
    Mutant("tri-misnumbered", "md5mesh", lambda d: _renumber(d, b"tri", 2, 0), ("MD206",)),
    Mutant("weight-misnumbered", "md5mesh", lambda d: _renumber(d, b"weight", 7, 70), ("MD206",)),
    Mutant("frame-misnumbered", "md5anim", lambda d: _frame_number(d, 3, 9), ("MD211",)),
    Mutant("octal-vert-start", "md5mesh", lambda d: _octal(d, b"vert", 12, 6), ("MD010",)),
    Mutant("octal-tri-corner", "md5mesh", lambda d: _octal(d, b"tri", 9, 2), ("MD010",)),
    Mutant("octal-small", "md5mesh", lambda d: _octal(d, b"weight", 3, 2), ("MD010",)),
    Mutant("octal-header", "md5anim", lambda d: _octal(d, b"frameRate", 0, 1), ("MD010",)),
    Mutant("inverted-bounds", "md5anim", lambda d: _invert_bounds(d, 2, 1), ("MD505",)),
    Mutant("shrunk-bounds", "pair", lambda d: _shrink_bounds(d, 4, 5), ("MD604",), exact=False, fixed=("bounds",)),
    Mutant("shrunk-bounds-min", "pair", lambda d: _shrink_bounds(d, 1, 0), ("MD604",), exact=False, fixed=("bounds",)),
    Mutant("zero-bias-weight", "md5mesh", lambda d: _zero_weight(d, 6), ("MD404",)),
    Mutant("zero-bias-weight-last", "md5mesh", lambda d: _zero_weight(d, 39), ("MD404",)),
    Mutant("unused-weight", "md5mesh", _unused_weight, ("MD411",)),
    Mutant("degenerate-tri", "md5mesh", _degenerate_tri, ("MD407",)),
    Mutant("missing-commandline-mesh", "md5mesh", _no_commandline, ("MD102",), exact=False, fixed=("commandline",)),
    Mutant("missing-commandline-anim", "md5anim", _no_commandline, ("MD102",), exact=False, fixed=("commandline",)),
]


# ---- comparing files ---------------------------------------------------------------------------
_TOKEN = re.compile(rb"\s+|[^\s]+")


def tokens(data: bytes) -> list[bytes]:
    """The bytes as whitespace runs and words: joined, they are the file again."""
    return _TOKEN.findall(data)


def token_changes(before: bytes, after: bytes) -> list[tuple[str, list[bytes], list[bytes]]]:
    """The non-equal difflib opcodes between the files as tokens: (tag, old tokens, new tokens).
    Lines are matched first (fast), then the tokens of each changed stretch."""
    la, lb = before.splitlines(keepends=True), after.splitlines(keepends=True)
    out = []
    for tag, i1, i2, j1, j2 in difflib.SequenceMatcher(None, la, lb, autojunk=False).get_opcodes():
        if tag == "equal":
            continue
        a, b = tokens(b"".join(la[i1:i2])), tokens(b"".join(lb[j1:j2]))
        sm = difflib.SequenceMatcher(None, a, b, autojunk=False)
        out.extend((t, a[x1:x2], b[y1:y2]) for t, x1, x2, y1, y2 in sm.get_opcodes() if t != "equal")
    return out


def values(doc) -> dict[str, object]:
    """Everything the reader read that the engine uses, without byte offsets: header scalars, names,
    and every block's values (NaN-safe comparisons: arrays as bytes)."""
    out: dict[str, object] = {"kind": doc.kind, "issues": [i.rule for i in doc.issues]}
    for name in ("version", "commandline", "num_joints", "num_meshes", "num_frames", "frame_rate",
                 "num_animated_components"):
        s = getattr(doc, name, None)
        out[name] = None if s is None else s.value
    def block(key, b):
        if b is None:
            out[key] = None
            return
        out[key] = np.asarray(b.values).tobytes() + repr(np.asarray(b.values).shape).encode()
        names = getattr(b, "names", None)
        if names is not None:
            out[key + ".names"] = list(names)
    for key in ("joints", "hierarchy", "bounds", "baseframe"):
        block(key, getattr(doc, key, None))
    frames = getattr(doc, "frames", None)
    if frames is not None:
        out["frames"] = (np.asarray(frames.values).tobytes(), np.asarray(frames.numbers).tobytes(),
                         np.diff(np.asarray(frames.starts)).tobytes())
    for m in getattr(doc, "meshes", None) or ():
        for k in ("name", "shader", "num_verts", "num_tris", "num_weights"):
            s = getattr(m, k)
            out[f"meshes[{m.index}].{k}"] = None if s is None else s.value
        for k in ("verts", "tris", "weights"):
            block(f"meshes[{m.index}].{k}", getattr(m, k))
    return out


def differing(a: dict, b: dict) -> set[str]:
    return {k for k in set(a) | set(b) if a.get(k) != b.get(k)}
