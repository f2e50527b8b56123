"""The MD5Version 6 (Doom 3 alpha, 2002) layout, read for structure only (docs/engine.md §8).

Doom 3 refuses these files (one unsupported-version diagnostic says so). Conversion tools such as
md5conv still read them, so the structure can be checked on request (the unsupported-version rule's
``check_structure`` option): counts against records, record numbering, bone parents by name, weight
and vertex references, channel attributes and key counts. The issues found here are kept apart in
``doc.variant_issues`` and never affect a v10 file.

md5mesh v6::

    numbones N
    bone i { name "n" bindpos x y z bindmat m00 .. m22 [parent "p"] }
    nummeshes N
    mesh i { shader "s" numverts N vert i u v first count ... numtris N tri i a b c ...
             numweights N weight i joint bias x y z ... }

md5anim v6::

    numchannels N
    channel i { joint "n" attribute x|y|z|yaw|pitch|roll starttime t endtime t framerate f
                strings N [...] range a b keys N v ... }
"""
from __future__ import annotations

import numpy as np

from schemas.document import ReaderIssue
from schemas.lexer import EOF, NAME, NUM, PUNCT, STR
from schemas.blocks import Layout
from schemas.issues import R
from schemas.reader.base import Reader

ATTRIBUTES = {"x", "y", "z", "yaw", "pitch", "roll"}
VERT6 = Layout("vert index u v first count", keyword="vert", ints=("index", "first", "count"))
TRI6 = Layout("tri index a b c", keyword="tri", ints=("index", "a", "b", "c"))
WEIGHT6 = Layout("weight index joint bias x y z", keyword="weight", ints=("index", "joint"))


class _V6(Reader):
    def fault(self, message: str, start: int, end: int | None = None, path: str = ""):
        self.issue(R.UNSUPPORTED_VERSION, f"MD5Version 6 structure: {message}", start, end, path)

    def unexpected(self, expected: str, path: str = "") -> None:  # report under the v6 label
        t = self.tok
        if t.kind == EOF:
            if not self.eof_reported:
                self.eof_reported = True
                self.fault(f"the file ends where {expected} was expected", max(0, len(self.data) - 1),
                           len(self.data), path)
            return
        self.fault(f"expected {expected}, found {self.describe(t)}", t.start, t.end, path)

    def count(self, kw: str, path: str) -> tuple[int | None, int]:
        at = self.tok.start
        if not self.is_kw(kw):
            self.unexpected(f"'{kw}'", path)
            return None, at
        self.advance()
        got = self.read_number(path, want_int=True)
        return (int(got[0]) if got is not None and got[0] == got[0] else None), at

    def index_block(self, kw: str, expect: int, path: str) -> bool:
        """``kw <i> {`` with i == expect."""
        self.advance()
        got = self.read_number(path, want_int=True)
        if got is not None and got[0] == got[0] and int(got[0]) != expect:
            self.fault(f"{kw} {int(got[0])} is numbered out of order (expected {expect})", got[1], got[2], path)
        return self.expect_punct("{", path)

    def skip_block(self):
        depth = 1
        while not self.at_eof() and depth:
            if self.tok.kind == PUNCT and self.tok.text == "{":
                depth += 1
            elif self.tok.kind == PUNCT and self.tok.text == "}":
                depth -= 1
            self.advance()

    def check_count(self, declared, at: int, found: int, what: str, path: str):
        if declared is not None and declared != found:
            self.fault(f"{path} declares {declared} {what} but {found} follow", at, at + 1, path)


def read_v6_mesh(r: Reader) -> list[ReaderIssue]:
    v = _V6(r.data, r.source)
    v.seek(max(0, r.data.find(b"numbones")))
    nbones, at = v.count("numbones", "numbones")
    names: list[str] = []
    while v.is_kw("bone"):
        path = f"bones[{len(names)}]"
        if v.index_block("bone", len(names), path):
            names.append(_v6_bone(v, len(names), path, names, at))
        else:
            v.skip_block()
            names.append("")
    v.check_count(nbones, at, len(names), "bones", "numbones")
    nmeshes, at = v.count("nummeshes", "nummeshes")
    m = 0
    while v.is_kw("mesh"):
        path = f"meshes[{m}]"
        if v.index_block("mesh", m, path):
            _v6_mesh(v, path, len(names))
        else:
            v.skip_block()
        m += 1
    v.check_count(nmeshes, at, m, "meshes", "nummeshes")
    return v.issues + [ReaderIssue(rule=R.UNSUPPORTED_VERSION, message=f"MD5Version 6 structure: {msg}",
                                   start=s, end=e) for rule, msg, s, e in v.lx.issues]


def _v6_bone(v: _V6, i: int, path: str, names: list[str], at: int) -> str:
    """One ``bone i { name .. bindpos .. bindmat .. [parent ..] }`` body: its name."""
    name, parent = "", None
    while not v.at_eof() and not (v.tok.kind == PUNCT and v.tok.text == "}"):
        kw = v.advance()
        if kw.text == "name":
            name = v.advance().text
        elif kw.text == "bindpos":
            for _ in range(3):
                v.read_number(f"{path}.bindpos")
        elif kw.text == "bindmat":
            _v6_bindmat(v, kw, i, path)
        elif kw.text == "parent":
            parent = v.advance()
        else:
            v.fault(f"unknown key {v.describe(kw)} in bone {i}", kw.start, kw.end, path)
    v.expect_punct("}", path)
    if name in names:
        v.fault(f"bone {i} repeats the name {name!r}", at, at + 1, path)
    if parent is not None and parent.text not in names:
        v.fault(f"bone {i} ({name!r}) names parent {parent.text!r}, which is not an earlier bone",
                parent.start, parent.end, f"{path}.parent")
    return name


def _v6_bindmat(v: _V6, kw, i: int, path: str) -> None:
    mat = 0
    while mat < 9 and (v.tok.kind == NUM or (v.tok.kind == PUNCT and v.tok.text == "-")):
        if v.read_number(f"{path}.bindmat") is None:
            break
        mat += 1
    if mat != 9:
        v.fault(f"bone {i} has a bindmat of {mat} values (expected 9)", kw.start, kw.end, path)


def _v6_mesh(v: _V6, path: str, nbones: int):
    if v.is_kw("shader"):
        v.advance()
        v.advance()
    blocks = {}
    for kw, rec, layout in (("numverts", "vert", VERT6), ("numtris", "tri", TRI6), ("numweights", "weight", WEIGHT6)):
        declared, at = v.count(kw, f"{path}.{kw}")
        vals, offs = v.read_rows(layout, (b"num", b"}"), f"{path}.{rec}s")
        v.check_count(declared, at, len(offs), f"{rec}s", f"{path}.{kw}")
        idx = vals[:, 0] if len(vals) else np.zeros(0)
        bad = np.flatnonzero(idx != np.arange(len(idx)))
        if bad.size:
            i = int(bad[0])
            v.fault(f"{rec} {idx[i]:g} is numbered out of order (expected {i})", int(offs[i]), None,
                    f"{path}.{rec}s[{i}]")
        blocks[rec] = (vals, offs)
    v.expect_punct("}", path)
    (verts, voff), (tris, toff), (weights, woff) = blocks["vert"], blocks["tri"], blocks["weight"]
    nv, nw = len(verts), len(weights)
    if nv:
        first, count = verts[:, 3], verts[:, 4]
        bad = np.flatnonzero((count < 1) | (first < 0) | (first + count > nw))
        if bad.size:
            i = int(bad[0])
            v.fault(f"vert {i} uses weights {first[i]:g}..{first[i] + count[i] - 1:g} of {nw} "
                    f"({bad.size} such verts)", int(voff[i]), None, f"{path}.verts[{i}]")
    if len(tris):
        corners = tris[:, 1:4]
        bad = np.flatnonzero(((corners < 0) | (corners >= nv)).any(axis=1))
        if bad.size:
            i = int(bad[0])
            v.fault(f"tri {i} references a vert outside 0..{nv - 1} ({bad.size} such tris)", int(toff[i]), None,
                    f"{path}.tris[{i}]")
    if nw:
        joint = weights[:, 1]
        bad = np.flatnonzero((joint < 0) | (joint >= nbones))
        if bad.size:
            i = int(bad[0])
            v.fault(f"weight {i} references bone {joint[i]:g} of {nbones} ({bad.size} such weights)",
                    int(woff[i]), None, f"{path}.weights[{i}]")


def read_v6_anim(r: Reader) -> list[ReaderIssue]:
    v = _V6(r.data, r.source)
    v.seek(max(0, r.data.find(b"numchannels")))
    nchan, at = v.count("numchannels", "numchannels")
    c = 0
    while v.is_kw("channel"):
        path = f"channels[{c}]"
        if v.index_block("channel", c, path):
            _v6_channel(v, c, path)
        else:
            v.skip_block()
        c += 1
    v.check_count(nchan, at, c, "channels", "numchannels")
    return v.issues + [ReaderIssue(rule=R.UNSUPPORTED_VERSION, message=f"MD5Version 6 structure: {msg}",
                                   start=s, end=e) for rule, msg, s, e in v.lx.issues]


class _Channel:
    """What one v6 ``channel i { ... }`` declares, read key by key."""

    def __init__(self, v: _V6, c: int, path: str):
        self.v, self.c, self.path = v, c, path
        self.lo = self.hi = self.nkeys = None
        self.keys_at = v.tok.start
        self.nvalues = 0

    def key(self, kw) -> None:
        v, path = self.v, self.path
        if kw.text == "joint":
            v.advance()
        elif kw.text == "attribute":
            a = v.advance()
            if a.text not in ATTRIBUTES:
                v.fault(f"channel {self.c} has attribute {a.text!r} (expected one of x y z yaw pitch roll)",
                        a.start, a.end, f"{path}.attribute")
        elif kw.text in ("starttime", "endtime", "framerate"):
            v.read_number(f"{path}.{kw.text}")
        elif kw.text == "strings":
            self.strings()
        elif kw.text == "range":
            a, b = v.read_number(f"{path}.range", True), v.read_number(f"{path}.range", True)
            self.lo, self.hi = (a[0] if a else None), (b[0] if b else None)
        elif kw.text == "keys":
            self.keys(kw)
        else:
            v.fault(f"unknown channel key {v.describe(kw)}", kw.start, kw.end, path)

    def strings(self) -> None:
        v = self.v
        got = v.read_number(f"{self.path}.strings", want_int=True)
        n = got[0] if got is not None and got[0] == got[0] else 0
        while n > 0 and v.tok.kind in (STR, NAME):     # never loop by the declared count alone
            v.advance()
            n -= 1

    def keys(self, kw) -> None:
        v = self.v
        got = v.read_number(f"{self.path}.keys", want_int=True)
        self.nkeys = int(got[0]) if got is not None and got[0] == got[0] else None
        self.keys_at = kw.start
        while v.tok.kind == NUM or (v.tok.kind == PUNCT and v.tok.text == "-"):
            if v.read_number(f"{self.path}.keys") is None:
                break
            self.nvalues += 1

    def check(self) -> None:
        v, c, at = self.v, self.c, self.keys_at
        if self.nkeys is not None and self.nkeys != self.nvalues:
            v.fault(f"channel {c} declares {self.nkeys} keys but {self.nvalues} values follow", at, at + 4,
                    f"{self.path}.keys")
        if self.nkeys is not None and self.lo is not None and self.hi is not None and self.hi - self.lo != self.nkeys:
            v.fault(f"channel {c} has range {self.lo:g} {self.hi:g} ({self.hi - self.lo:g} frames) but "
                    f"{self.nkeys} keys", at, at + 4, f"{self.path}.range")


def _v6_channel(v: _V6, c: int, path: str):
    ch = _Channel(v, c, path)
    while not v.at_eof() and not (v.tok.kind == PUNCT and v.tok.text == "}"):
        kw = v.advance()
        if kw.kind not in (NAME, STR):
            v.fault(f"expected a channel key, found {v.describe(kw)}", kw.start, kw.end, path)
            continue
        ch.key(kw)
    v.expect_punct("}", path)
    ch.check()
