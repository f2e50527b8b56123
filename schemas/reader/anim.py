"""The md5anim reader (docs/engine.md §3.1)."""
from __future__ import annotations

from typing import Callable

import numpy as np

from schemas.blocks import BaseframeBlock, BoundsBlock, FrameBlock, HierarchyBlock, engine_ints
from schemas.document import AnimDocument
from schemas.lexer import NAME, NUM, PUNCT, STR
from schemas.reader import fast
from schemas.reader.base import Reader
from schemas.reader.header import check_int_fields, end_of_file, read_header
from schemas.reader.mesh import _ends
from schemas.source import SourceMap

KNOWN = {"MD5Version", "commandline", "numFrames", "numJoints", "frameRate", "numAnimatedComponents",
         "hierarchy", "bounds", "baseframe", "frame"}


def read_anim(data: bytes, source: SourceMap, mode: str = "auto") -> AnimDocument:
    r = Reader(data, source, concat_strings=False, mode=mode)
    body, f = read_header(r, KNOWN)
    if body:
        f["num_frames"] = r.keyword_int("numFrames", "numFrames", KNOWN)
        f["num_joints"] = r.keyword_int("numJoints", "numJoints", KNOWN)
        f["frame_rate"] = r.keyword_int("frameRate", "frameRate", KNOWN)
        f["num_animated_components"] = r.keyword_int("numAnimatedComponents", "numAnimatedComponents", KNOWN)
        names: list[str] = []
        f["hierarchy"] = _block(r, "hierarchy", HierarchyBlock, f["num_joints"], names=names)
        f["bounds"] = _block(r, "bounds", BoundsBlock, f["num_frames"])
        f["baseframe"] = _block(r, "baseframe", BaseframeBlock, f["num_joints"])
        r.declared_frames = f["num_frames"].int_value if f["num_frames"] is not None else None
        f["frames"] = _frames(r)
        f["complete"] = True
    if not body and f.get("variant") in ("v6", "v6-body") and b"numchannels" in data:
        from schemas.reader.v6 import read_v6_anim
        f["variant_issues"] = read_v6_anim(r)
    f.update(end_of_file(r, body))
    return AnimDocument(source=source, **f)


def _block(r: Reader, kw: str, cls, declared, names: list[str] | None = None):
    start = r.tok.start
    complete = False
    if r.open_block(kw, KNOWN, kw):
        r.within = (f"the {kw} block", "entry" if kw != "hierarchy" else "joint",
                    declared.int_value if declared is not None else None)
        vals, offs = r.read_rows(cls.LAYOUT, (b"}",), kw, names=names)
        complete = _ends(r, "'}'", kw, f"the {kw} block", len(offs), declared)
        r.within = None
        end = r.close_block(kw, KNOWN)
    else:
        vals, offs, end = np.zeros((0, len(cls.FIELDS))), np.zeros(0, np.int64), start
    extra = {"names": ((names or []) + [""] * len(offs))[: len(offs)]} if names is not None else {}
    block = cls(path=kw, values=vals, offsets=offs, start=start, end=end, complete=complete, **extra)
    check_int_fields(r, block)
    return block


def _frames(r: Reader) -> FrameBlock:
    numbers: list[np.ndarray] = []
    offsets: list[np.ndarray] = []
    braces: list[np.ndarray] = []
    counts: list[np.ndarray] = []
    values: list[np.ndarray] = []

    def add(nums, offs, brs, starts, vals):
        numbers.append(np.asarray(nums, np.float64))
        offsets.append(np.asarray(offs, np.int64))
        braces.append(np.asarray(brs, np.int64))
        counts.append(np.diff(np.asarray(starts, np.int64)))
        values.append(np.asarray(vals, np.float64))

    if not r.is_kw("frame") and (r.declared_frames is None or r.declared_frames > 0):
        r.unexpected("'frame'", "frames[0]")
    while not r.at_eof():
        if not r.is_kw("frame"):
            nread = sum(len(x) for x in numbers)
            want = r.declared_frames
            if want is not None and nread < want:
                r.unexpected("'frame'", f"frames[{nread}]")
                while not r.at_eof() and not r.is_kw("frame"):
                    r.advance()
                continue
            break
        start = r.tok.start
        last = r.data.rfind(b"}")
        if r.mode != "token" and last > start and r.wants_fast(start, last):
            r.sections(start, last + 1, lambda lo, hi: fast.parse_frames(r.data, lo, hi),
                       lambda at, hi: _frame_boundary(r.data, at, hi), lambda lo, hi: _token_frames(r, hi, add, lambda: sum(len(x) for x in numbers)),
                       lambda got: add(*got))
            r.seek(max(last + 1, r.tok.start))
            continue
        at = r.tok.start
        _slow_frame(r, add, sum(len(x) for x in numbers))
        r.read_path["token"] += max(0, r.tok.start - at)
    n = sum(len(x) for x in numbers)
    cat = (lambda xs, dt: (xs[0] if len(xs) == 1 else np.concatenate(xs)).astype(dt, copy=False) if xs else np.zeros(0, dt))
    c = cat(counts, np.int64)
    nf = cat(numbers, np.float64)
    safe = engine_ints(np.where(np.isnan(nf), -1.0, nf))   # an unreadable frame number is never a position
    return FrameBlock(numbers=safe if n else np.zeros(0, np.int64),
                      numbers_float=nf, offsets=cat(offsets, np.int64),
                      starts=np.concatenate(([0], np.cumsum(c))).astype(np.int64), values=cat(values, np.float64),
                      brace_offsets=cat(braces, np.int64), complete=not r.eof_reported)


def _frame_boundary(data: bytes, at: int, end: int) -> int | None:
    i = data.find(b"frame", at, end)
    return None if i < 0 else i


def _token_frames(r: Reader, hi: int, add, read: Callable[[], int]) -> None:
    """The frames of a piece the fast path could not read, token by token."""
    while not r.at_eof() and r.tok.start < hi:
        if r.is_kw("frame"):
            _slow_frame(r, add, read())
        else:
            r.unexpected("'frame'", "frames")
            while not r.at_eof() and r.tok.start < hi and not r.is_kw("frame"):
                r.advance()


def _slow_frame(r: Reader, add, index: int):
    """One ``frame N { values }`` block, token by token (``index``: its position)."""
    kw = r.advance()
    path = "frames"
    got = r.read_number(path, want_int=True)
    number = float(got[0]) if got is not None else np.nan
    brace = r.tok.start
    vals: list[float] = []
    closed = False
    if r.expect_punct("{", path):
        while not r.at_eof():
            t = r.tok
            if t.kind == PUNCT and t.text == "}":
                r.advance()
                closed = True
                break
            if t.kind in (NAME, STR) and t.text == "frame":
                r.unexpected("'}'", path)
                break
            if t.kind == NUM or (t.kind == PUNCT and t.text in ("-", "+")) or t.kind == NAME:
                got = r.read_number(path)
                if got is None:
                    r.advance()
                    continue
                vals.append(float(got[0]))
                continue
            r.unexpected("a number or '}'", path)
            r.advance()
        if r.at_eof() and not closed:
            want = r.declared_frames
            r.unexpected("'}'", f"frames[{index}]", inside=f"frame {index}" + (f" of {want}" if want is not None else ""))
    add([number], [kw.start], [brace], [0, len(vals)], vals)
