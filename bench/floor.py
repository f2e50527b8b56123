#!/usr/bin/env python3
"""The numpy floor: the fastest plain-numpy parse of the numbers md5lint reads.

    python bench/floor.py FILE [--method METHOD] [--time]

Reads every numeric field that md5lint reads, into numpy arrays, with no
checks at all, and prints the counts:

  md5mesh  header (version, numJoints, numMeshes), joints (name, parent,
           pos xyz, quat xyz), per mesh: shader, verts (index, u, v, start,
           count), tris (index, a, b, c), weights (index, joint, bias, xyz)
  md5anim  header (version, numFrames, numJoints, frameRate,
           numAnimatedComponents), hierarchy (name, parent, flags, start),
           bounds (min xyz, max xyz), baseframe (pos xyz, quat xyz),
           frames (frame number, numAnimatedComponents values each)

It assumes a valid file (as written by exporters and by gen_md5.py): no
comments inside the bulk record sections, records in the canonical layout.
It is a lower bound for md5lint's reader, not a reader.

Methods (see bench/README.md for timings; the default, hybrid, is the fastest):
  hybrid      per section the fastest of the below: loadtxt(usecols) for
              verts/weights/bounds/baseframe, fromstring(int64) for tris,
              frames blanked in place (frames_inplace) then fromstring
  fromstring  per-section slicing, bytes.replace of the record keyword by
              spaces, bytes.translate of the brackets to spaces (same-length
              copies), np.fromstring(sep=" "); tris parsed as int64;
              frames blanked in place (frames_inplace)
  fromstring-chunked  as fromstring, in 256 KiB line-aligned chunks
  fromstring-del  as fromstring but deleting keyword/brackets and parsing
              every section as float64 (the textbook version)
  loadtxt     per-section slicing, np.loadtxt(usecols=...) on the raw lines
  split       per-section slicing, cleaning as fromstring, then
              np.array(list(map(float, s.split())))
  vector      per-section slicing, cleaning as fromstring, then vectorised
              fixed-point digit parsing (numpy uint8 arithmetic + matmul)
              instead of strtod; exact for [-]digits[.digits] up to 15
              characters, falls back to fromstring for anything else
"""

from __future__ import annotations

import io
import sys
import time

import numpy as np

# ---------------------------------------------------------------------------
# number-block parsers: bytes section -> float64 array (rows, ncols)
# `kw` is the record keyword to drop (b"vert", b"frame", ...) or None,
# `brackets` the bracket bytes to drop.
# ---------------------------------------------------------------------------


def _clean(sec: bytes, kw: bytes | None, brackets: bytes) -> bytes:
    if kw is not None:
        sec = sec.replace(kw, b"")
    return sec.translate(None, brackets)


_BLANK = {b"": bytes(range(256))}


def _blank(sec: bytes, kw: bytes | None, brackets: bytes) -> bytes:
    """Like _clean, but overwrites with spaces (same length: faster copies)."""
    if kw is not None:
        sec = sec.replace(kw, b" " * len(kw))
    tab = _BLANK.get(brackets)
    if tab is None:
        tab = _BLANK[brackets] = bytes.maketrans(brackets, b" " * len(brackets))
    return sec.translate(tab) if brackets else sec


def parse_fromstring(sec, kw, brackets, ncols, dtype=np.float64):
    a = np.fromstring(_blank(sec, kw, brackets), dtype=dtype, sep=" ")
    return a.reshape(-1, ncols)


def parse_fromstring_del(sec, kw, brackets, ncols, dtype=np.float64):
    # naive variant: delete instead of blanking, and always float64
    a = np.fromstring(_clean(sec, kw, brackets), dtype=np.float64, sep=" ")
    return a.reshape(-1, ncols)


def parse_fromstring_chunked(sec, kw, brackets, ncols, dtype=np.float64, size=1 << 18):
    # as fromstring, but replace/translate/parse in ~256 KiB line-aligned chunks
    # (cache-sized copies instead of section-sized ones)
    out = []
    lo, n = 0, len(sec)
    while lo < n:
        hi = sec.find(b"\n", lo + size)
        hi = n if hi < 0 else hi
        out.append(np.fromstring(_blank(sec[lo:hi], kw, brackets), dtype=dtype, sep=" "))
        lo = hi
    a = np.concatenate(out) if out else np.empty(0, dtype)
    return a.reshape(-1, ncols)


def parse_hybrid(sec, kw, brackets, ncols, dtype=np.float64):
    # the fastest per section (bench/README.md): loadtxt(usecols) for the mixed
    # float rows (verts, weights, bounds, baseframe), fromstring for all-int rows
    # (tris, as int64); frames use frames_inplace
    if dtype != np.float64 or kw == b"frame":
        return parse_fromstring(sec, kw, brackets, ncols, dtype)
    return parse_loadtxt(sec, kw, brackets, ncols, dtype)


def parse_split(sec, kw, brackets, ncols, dtype=np.float64):
    a = np.array(list(map(float, _clean(sec, kw, brackets).split())), dtype=np.float64)
    return a.reshape(-1, ncols)


def parse_loadtxt(sec, kw, brackets, ncols, dtype=np.float64):
    # raw lines; the keyword and bracket tokens are skipped with usecols.
    # Layouts: vert i ( u v ) s c | tri i a b c | weight i j b ( x y z )
    #          ( x y z ) ( x y z ) for bounds/baseframe.  Frames are
    #          free-form (wrapped lines), loadtxt cannot read them directly.
    layouts = {
        b"vert": (1, 3, 4, 6, 7),
        b"tri": (1, 2, 3, 4),
        b"weight": (1, 2, 3, 5, 6, 7),
        None: (1, 2, 3, 6, 7, 8),
    }
    if kw == b"frame":
        return parse_fromstring(sec, kw, brackets, ncols)
    cols = layouts[kw]
    a = np.loadtxt(io.StringIO(sec.decode("latin-1")), usecols=cols, dtype=dtype, ndmin=2,
                   comments=None)
    return a.reshape(-1, ncols)


_W = 16
_P10 = 10.0 ** np.arange(_W - 1, -1, -1)
_P10K = 10.0 ** np.arange(0, _W)


def _vector_chunk(b: np.ndarray) -> np.ndarray:
    # b: uint8 with numbers separated by bytes <= 32; begins and ends with whitespace.
    nz = (b > 32).view(np.int8)
    d = np.diff(nz)
    starts = np.flatnonzero(d == 1) + 1
    ends = np.flatnonzero(d == -1) + 1
    lens = ends - starts
    if lens.size and lens.max() > _W:
        raise ValueError("long token")
    pad = np.concatenate([np.full(_W, 32, np.uint8), b])
    win = np.lib.stride_tricks.sliding_window_view(pad, _W)
    m = win[ends]                     # (n, W) right-aligned token bytes (+ left junk)
    col = np.arange(_W, dtype=np.int64)
    valid = col >= (_W - lens)[:, None]
    m = np.where(valid, m, np.uint8(48))
    neg = b[starts] == 45
    isdot = m == 46
    dotcol = isdot.argmax(axis=1)
    hasdot = isdot[np.arange(m.shape[0]), dotcol]
    bad = (m < 45) | (m > 57) | (m == 47)
    if bad.any():
        raise ValueError("not fixed point")
    dig = m.astype(np.float64)
    dig -= 48.0
    dig[isdot] = 0.0
    dig[m == 45] = 0.0
    x = dig @ _P10
    dotcol = np.where(hasdot, dotcol, -1)
    left = col < dotcol[:, None]
    xl = np.where(left, dig, 0.0) @ _P10
    mant = xl / 10.0 + (x - xl)
    k = np.where(hasdot, _W - 1 - dotcol, 0)
    v = mant / _P10K[k]
    return np.where(neg, -v, v)


def parse_vector(sec, kw, brackets, ncols, dtype=np.float64):
    s = _clean(sec, kw, brackets)
    try:
        b = np.frombuffer(s, np.uint8)
        out = []
        step = 1 << 22
        lo = 0
        while lo < b.size:
            hi = lo + step
            if hi >= b.size:
                hi = b.size
            else:
                ws = np.flatnonzero(b[hi:hi + 4096] <= 32)
                hi = hi + int(ws[0]) if ws.size else b.size
            chunk = np.concatenate([[32], b[lo:hi], [32]]).astype(np.uint8)
            out.append(_vector_chunk(chunk))
            lo = hi
        a = np.concatenate(out) if out else np.empty(0)
    except ValueError:
        a = np.fromstring(s, dtype=np.float64, sep=" ")
    return a.reshape(-1, ncols)


METHODS = {
    "hybrid": parse_hybrid,
    "fromstring": parse_fromstring,
    "fromstring-del": parse_fromstring_del,
    "fromstring-chunked": parse_fromstring_chunked,
    "loadtxt": parse_loadtxt,
    "split": parse_split,
    "vector": parse_vector,
}

# ---------------------------------------------------------------------------
# file structure (shared by all methods)
# ---------------------------------------------------------------------------


def _int_after(data: bytes, key: bytes, pos: int = 0) -> tuple[int, int]:
    """Value of the integer after `key` (searched from pos), and the end of its line."""
    i = data.index(key, pos) + len(key)
    e = data.index(b"\n", i)
    return int(data[i:e].split(b"//")[0]), e + 1


def _block(data: bytes, key: bytes, pos: int = 0) -> tuple[bytes, int]:
    """Body of `key {` ... `}` (no nested braces), and the position after it."""
    i = data.index(key, pos)
    i = data.index(b"{", i) + 1
    e = data.index(b"}", i)
    return data[i:e], e + 1


def _named_rows(body: bytes, ncols: int):
    """Small named-record blocks (joints, hierarchy): "name" n n ... // comment."""
    names, rows = [], []
    for line in body.split(b"\n"):
        line = line.split(b"//", 1)[0] if b"//" in line.rsplit(b'"', 1)[-1] else line
        if b'"' not in line:
            continue
        _, name, rest = line.split(b'"', 2)
        if b"//" in rest:
            rest = rest.split(b"//", 1)[0]
        names.append(name)
        rows.append(rest.translate(None, b"()").split())
    a = np.array(rows, dtype=np.float64).reshape(-1, ncols)
    return names, a


def frames_inplace(data: bytes, start: int, ncols: int) -> np.ndarray:
    """Frames without whole-section replace/translate copies: one mutable copy,
    blank each `frame`, `{` and `}` in place (one find per frame), one read-only
    copy for np.fromstring. Keeps the frame number as the first value of a row."""
    ba = bytearray(memoryview(data)[start:])
    find, index = ba.find, ba.index
    sp = b"     "
    i = find(b"frame")
    while i >= 0:
        j = index(b"{", i)
        ba[i:i + 5] = sp
        ba[j] = 32
        k = index(b"}", j)
        ba[k] = 32
        i = find(b"frame", k)
    a = np.fromstring(bytes(ba), dtype=np.float64, sep=" ")
    return a.reshape(-1, ncols)


def read_mesh(data: bytes, parse):
    version, _ = _int_after(data, b"MD5Version")
    nj, _ = _int_after(data, b"numJoints")
    nm, _ = _int_after(data, b"numMeshes")
    jbody, pos = _block(data, b"joints")
    jnames, j = _named_rows(jbody, 7)
    joints = {"names": jnames, "parent": j[:, 0].astype(np.int64, copy=False), "pos": j[:, 1:4], "quat": j[:, 4:7]}
    meshes = []
    while True:
        i = data.find(b"mesh", pos)
        if i < 0:
            break
        i = data.index(b"{", i) + 1
        sh = data.index(b"shader", i)
        q1 = data.index(b'"', sh) + 1
        q2 = data.index(b'"', q1)
        shader = data[q1:q2]
        _, vs = _int_after(data, b"numverts", q2)
        te = data.index(b"numtris", vs)
        _, ts = _int_after(data, b"numtris", te)
        we = data.index(b"numweights", ts)
        _, ws = _int_after(data, b"numweights", we)
        end = data.index(b"}", ws)
        v = parse(data[vs:te], b"vert", b"()", 5)
        t = parse(data[ts:we], b"tri", b"", 4, np.int64)
        w = parse(data[ws:end], b"weight", b"()", 6)
        meshes.append({
            "shader": shader,
            "vert_index": v[:, 0].astype(np.int64, copy=False), "uv": v[:, 1:3],
            "vert_start": v[:, 3].astype(np.int64, copy=False), "vert_count": v[:, 4].astype(np.int64, copy=False),
            "tri_index": t[:, 0].astype(np.int64, copy=False), "tris": t[:, 1:4].astype(np.int64, copy=False),
            "weight_index": w[:, 0].astype(np.int64, copy=False), "weight_joint": w[:, 1].astype(np.int64, copy=False),
            "bias": w[:, 2], "weight_pos": w[:, 3:6],
        })
        pos = end + 1
    return {"version": version, "numJoints": nj, "numMeshes": nm, "joints": joints, "meshes": meshes}


def read_anim(data: bytes, parse):
    version, _ = _int_after(data, b"MD5Version")
    nf, _ = _int_after(data, b"numFrames")
    nj, _ = _int_after(data, b"numJoints")
    rate, _ = _int_after(data, b"frameRate")
    nac, _ = _int_after(data, b"numAnimatedComponents")
    hbody, pos = _block(data, b"hierarchy")
    hnames, h = _named_rows(hbody, 3)
    h = h.astype(np.int64, copy=False)
    i = data.index(b"bounds", pos)
    bs = data.index(b"{", i) + 1
    be = data.index(b"}", bs)
    bounds = parse(data[bs:be], None, b"()", 6)
    i = data.index(b"baseframe", be)
    fs = data.index(b"{", i) + 1
    fe = data.index(b"}", fs)
    base = parse(data[fs:fe], None, b"()", 6)
    frames_start = data.index(b"frame", fe + 1)
    if parse is parse_fromstring or parse is parse_hybrid:
        fr = frames_inplace(data, frames_start, nac + 1)
    else:
        fr = parse(data[frames_start:], b"frame", b"{}", nac + 1)
    return {
        "version": version, "numFrames": nf, "numJoints": nj, "frameRate": rate,
        "numAnimatedComponents": nac,
        "hierarchy": {"names": hnames, "parent": h[:, 0], "flags": h[:, 1], "start": h[:, 2]},
        "bounds_min": bounds[:, 0:3], "bounds_max": bounds[:, 3:6],
        "base_pos": base[:, 0:3], "base_quat": base[:, 3:6],
        "frame_numbers": fr[:, 0].astype(np.int64, copy=False), "frames": fr[:, 1:],
    }


def main(argv=None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    method = "hybrid"
    show_time = False
    if "--method" in args:
        k = args.index("--method")
        method = args[k + 1]
        del args[k:k + 2]
    if "--time" in args:
        args.remove("--time")
        show_time = True
    parse = METHODS[method]
    for path in args:
        t0 = time.perf_counter()
        with open(path, "rb") as f:
            data = f.read()
        if b"numMeshes" in data[:4096]:
            d = read_mesh(data, parse)
            nv = sum(m["uv"].shape[0] for m in d["meshes"])
            nt = sum(m["tris"].shape[0] for m in d["meshes"])
            nw = sum(m["bias"].shape[0] for m in d["meshes"])
            msg = (f"{path}: md5mesh joints={len(d['joints']['names'])} meshes={len(d['meshes'])} "
                   f"verts={nv} tris={nt} weights={nw}")
        else:
            d = read_anim(data, parse)
            msg = (f"{path}: md5anim joints={len(d['hierarchy']['names'])} "
                   f"bounds={d['bounds_min'].shape[0]} baseframe={d['base_pos'].shape[0]} "
                   f"frames={d['frames'].shape[0]} components={d['frames'].shape[1]}")
        if show_time:
            msg += f" [{method} {time.perf_counter() - t0:.3f}s]"
        print(msg)
    return 0


if __name__ == "__main__":
    sys.exit(main())
