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
        i = len(names)
        path = f"bones[{i}]"
        if not v.index_block("bone", i, path):
            v.skip_block()
            names.append("")
            continue
        name, parent, mat = "", None, 0
        while not v.at_eof() and not (v.tok.kind == PUNCT and v.tok.text == "}"):
            kw = v.advance()
            if kw.text == "name":
                name = v.advance().text
            elif kw.text == "bindpos":
                for _ in range(3):
                    v.read_number(f"{path}.bindpos")
            elif kw.text == "bindmat":
                while mat < 9 and (v.tok.kind == NUM or (v.tok.kind == PUNCT and v.tok.text == "-")):
                    if v.read_number(f"{path}.bindmat") is None:
                        break
                    mat += 1
                if mat != 9:
                    v.fault(f"bone {i} has a bindmat of {mat} values (expected 9)", kw.start, kw.end, path)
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
        names.append(name)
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


def _v6_channel(v: _V6, c: int, path: str):
    lo = hi = nkeys = None
    keys_at = v.tok.start
    nvalues = 0
    while not v.at_eof() and not (v.tok.kind == PUNCT and v.tok.text == "}"):
        kw = v.advance()
        if kw.kind not in (NAME, STR):
            v.fault(f"expected a channel key, found {v.describe(kw)}", kw.start, kw.end, path)
            continue
        if kw.text == "joint":
            v.advance()
        elif kw.text == "attribute":
            a = v.advance()
            if a.text not in ATTRIBUTES:
                v.fault(f"channel {c} has attribute {a.text!r} (expected one of x y z yaw pitch roll)",
                        a.start, a.end, f"{path}.attribute")
        elif kw.text in ("starttime", "endtime", "framerate"):
            v.read_number(f"{path}.{kw.text}")
        elif kw.text == "strings":
            got = v.read_number(f"{path}.strings", want_int=True)
            for _ in range(int(got[0]) if got is not None and got[0] == got[0] and got[0] > 0 else 0):
                if v.tok.kind in (STR, NAME):
                    v.advance()
        elif kw.text == "range":
            a, b = v.read_number(f"{path}.range", True), v.read_number(f"{path}.range", True)
            lo, hi = (a[0] if a else None), (b[0] if b else None)
        elif kw.text == "keys":
            got = v.read_number(f"{path}.keys", want_int=True)
            nkeys, keys_at = (int(got[0]) if got is not None and got[0] == got[0] else None), kw.start
            while v.tok.kind == NUM or (v.tok.kind == PUNCT and v.tok.text == "-"):
                if v.read_number(f"{path}.keys") is None:
                    break
                nvalues += 1
        else:
            v.fault(f"unknown channel key {v.describe(kw)}", kw.start, kw.end, path)
    v.expect_punct("}", path)
    if nkeys is not None and nkeys != nvalues:
        v.fault(f"channel {c} declares {nkeys} keys but {nvalues} values follow", keys_at, keys_at + 4,
                f"{path}.keys")
    if nkeys is not None and lo is not None and hi is not None and hi - lo != nkeys:
        v.fault(f"channel {c} has range {lo:g} {hi:g} ({hi - lo:g} frames) but {nkeys} keys", keys_at,
                keys_at + 4, f"{path}.range")
