"""The md5anim reader (engine-behaviour.md §3.1)."""
from __future__ import annotations

import numpy as np

from schemas.blocks import BaseframeBlock, BoundsBlock, FrameBlock, HierarchyBlock
from schemas.document import AnimDocument
from schemas.lexer import NAME, NUM, PUNCT, STR
from schemas.reader import fast
from schemas.reader.base import FAST_CHUNK, FAST_MIN_BYTES, FAST_SPLIT_MIN, L_CLOSE, L_NAME, L_NUM, L_OPEN, Reader
from schemas.reader.header import check_int_fields, finish, read_header
from schemas.source import SourceMap

KNOWN = {"MD5Version", "commandline", "numFrames", "numJoints", "frameRate", "numAnimatedComponents",
         "hierarchy", "bounds", "baseframe", "frame"}

HIER = (L_NAME, L_NUM, L_NUM, L_NUM)
BOX = (L_OPEN, L_NUM, L_NUM, L_NUM, L_CLOSE, L_OPEN, L_NUM, L_NUM, L_NUM, L_CLOSE)


def read_anim(data: bytes, source: SourceMap) -> AnimDocument:
    r = Reader(data, source, concat_strings=False)
    doc = AnimDocument(source=source)
    body = read_header(r, KNOWN, doc)
    if body:
        doc.num_frames = r.keyword_int("numFrames", "numFrames", KNOWN)
        doc.num_joints = r.keyword_int("numJoints", "numJoints", KNOWN)
        doc.frame_rate = r.keyword_int("frameRate", "frameRate", KNOWN)
        doc.num_animated_components = r.keyword_int("numAnimatedComponents", "numAnimatedComponents", KNOWN)
        names: list[str] = []
        doc.hierarchy = _block(r, "hierarchy", HIER, HierarchyBlock, names=names)
        doc.bounds = _block(r, "bounds", BOX, BoundsBlock)
        doc.baseframe = _block(r, "baseframe", BOX, BaseframeBlock)
        r.declared_frames = doc.num_frames.int_value if doc.num_frames is not None else None
        doc.frames = _frames(r)
        doc.complete = True
    if not body and doc.variant in ("v6", "v6-body") and b"numchannels" in data:
        from schemas.reader.v6 import read_v6_anim
        doc.variant_issues = read_v6_anim(r)
    finish(r, doc, body)
    return doc


def _block(r: Reader, kw: str, layout, cls, names: list[str] | None = None):
    start = r.tok.start
    if r.open_block(kw, KNOWN, kw):
        vals, offs = r.read_rows(layout, None, (b"}",), kw, names=names)
        end = r.close_block(kw, KNOWN)
    else:
        vals, offs, end = np.zeros((0, len(cls.FIELDS))), np.zeros(0, np.int64), start
    extra = {"names": ((names or []) + [""] * len(offs))[: len(offs)]} if names is not None else {}
    block = cls(path=kw, values=vals, offsets=offs, start=start, end=end, **extra)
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
        if last - start >= FAST_MIN_BYTES:
            _fast_or_slow(r, start, last + 1, add)
            r.seek(max(last + 1, r.tok.start))
            continue
        _slow_frame(r, add)
    n = sum(len(x) for x in numbers)
    cat = (lambda xs, dt: (xs[0] if len(xs) == 1 else np.concatenate(xs)).astype(dt, copy=False) if xs else np.zeros(0, dt))
    c = cat(counts, np.int64)
    nf = cat(numbers, np.float64)
    safe = np.trunc(np.clip(np.nan_to_num(nf, nan=-1.0), -2.0**62, 2.0**62)).astype(np.int64)
    return FrameBlock(numbers=safe if n else np.zeros(0, np.int64),
                      numbers_float=nf, offsets=cat(offsets, np.int64),
                      starts=np.concatenate(([0], np.cumsum(c))).astype(np.int64), values=cat(values, np.float64),
                      brace_offsets=cat(braces, np.int64))


def _frame_boundary(data: bytes, at: int, end: int) -> int:
    i = data.find(b"frame", at, end)
    return end if i < 0 else i


def _fast_or_slow(r: Reader, lo: int, hi: int, add):
    """Frames in [lo, hi): numpy in pieces; a failing piece is halved, small bad pieces read slowly."""
    pos = lo
    while pos < hi:
        cut = hi if hi - pos <= FAST_CHUNK else _frame_boundary(r.data, pos + FAST_CHUNK, hi)
        _piece(r, pos, cut, add)
        pos = cut


def _piece(r: Reader, lo: int, hi: int, add):
    got = fast.parse_frames(r.data, lo, hi)
    if got is not None:
        add(*got)
        return
    if hi - lo > FAST_SPLIT_MIN:
        mid = _frame_boundary(r.data, lo + (hi - lo) // 2, hi)
        if lo < mid < hi:
            _piece(r, lo, mid, add)
            _piece(r, mid, hi, add)
            return
    r.seek(lo)
    while not r.at_eof() and r.tok.start < hi:
        if r.is_kw("frame"):
            _slow_frame(r, add)
        else:
            r.unexpected("'frame'", "frames")
            while not r.at_eof() and r.tok.start < hi and not r.is_kw("frame"):
                r.advance()


def _slow_frame(r: Reader, add):
    """One ``frame N { values }`` block, token by token."""
    kw = r.advance()
    path = "frames"
    got = r.read_number(path, want_int=True)
    number = float(got[0]) if got is not None else np.nan
    brace = r.tok.start
    vals: list[float] = []
    if r.expect_punct("{", path):
        while not r.at_eof():
            t = r.tok
            if t.kind == PUNCT and t.text == "}":
                r.advance()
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
    add([number], [kw.start], [brace], [0, len(vals)], vals)
