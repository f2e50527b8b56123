"""Tolerant recursive-descent reading shared by the md5mesh, md5anim and md5camera readers.

The grammar is the engine's (fixed order, case-sensitive keywords); where the engine would stop
with a load error we report one located issue and recover at the next record or block, so one run
reports every defect without cascades. Counts are never trusted: records are read until the next
keyword, and the count rules compare.

Two paths read a section of records, with one fall-back mechanism (``Reader.sections``): the numpy
fast path (schemas/reader/fast.py) reads a piece when it can prove the engine reads it the same way;
a piece it cannot read is halved down to ``FAST_SPLIT_MIN`` and what still fails is read by the
token parser. ``mode`` chooses: ``auto`` (the fast path for sections of ``FAST_MIN_BYTES`` or more),
``fast`` (the fast path for every section) or ``token`` (never the fast path); the document's
``read_path`` says how many bytes each path read.
"""
from __future__ import annotations

import re
from typing import Callable

import numpy as np

from schemas.blocks import CLOSE, KW, NAME as L_NAME, NUM as L_NUM, OPEN, Layout, Scalar
from schemas.document import ReaderIssue
from schemas.issues import R
from schemas.lexer import EOF, ISSUE_CAP, NAME, NUM, PUNCT, STR, Lexer, Tok, is_nonfinite_name
from schemas.reader import fast
from schemas.source import SourceMap

FAST_CLASS = {KW: fast.KW, L_NUM: fast.NUM, OPEN: fast.OPEN, CLOSE: fast.CLOSE}
MODES = ("auto", "fast", "token")

FAST_MIN_BYTES = 2048           # auto: below this the token parser is as fast
FAST_CHUNK = 1 << 20            # fast-path pieces: small enough that their passes stay in cache
FAST_SPLIT_MIN = 64 << 10       # a failing piece is halved down to this, then read by tokens

VERSION_NAMES = {
    6: "MD5Version 6 is the Doom 3 alpha (2002) layout",
    11: "MD5Version 11 is a later extension (ET:QW-era: mesh names, flags, vertex colours)",
    12: "MD5Version 12 is a later extension (per-vertex normals, tangents and colours)",
}


class Reader:
    def __init__(self, data: bytes, source: SourceMap, *, concat_strings: bool = False, mode: str = "auto"):
        if mode not in MODES:
            raise ValueError(f"reader mode must be one of {MODES}, not {mode!r}")
        self.data = data
        self.source = source
        self.mode = mode
        self.read_path = {"fast": 0, "token": 0}   # bytes of record sections read by each path
        self.lx = Lexer(data, concat_strings=concat_strings)
        self.issues: list[ReaderIssue] = []
        self.tok: Tok = self.lx.next()
        self.prev_end = 0
        self.eof_reported = False
        self.required_end = 0      # end of the last token the grammar required
        self.declared_frames: int | None = None
        self.within: tuple[str, str, int | None] | None = None   # (block, record noun, declared count) being read
        self.counts: dict[str, int] = {}
        self.last_over: dict[str, tuple[int, int]] = {}

    # ---------------------------------------------------------------- tokens and issues
    def advance(self) -> Tok:
        t = self.tok
        self.prev_end = t.end
        if t.end > self.required_end:
            self.required_end = t.end
        self.tok = self.lx.next()
        return t

    def seek(self, pos: int):
        """Continue lexing at byte ``pos`` (after a fast-path section)."""
        self.lx.pos = pos
        self.lx._peeked = None
        self.prev_end = pos
        self.required_end = max(self.required_end, pos)
        self.tok = self.lx.next()

    def issue(self, rule: str, message: str, start: int, end: int | None = None, path: str = ""):
        n = self.counts[rule] = self.counts.get(rule, 0) + 1
        if n > ISSUE_CAP:            # hostile input: list the first ones, count the rest
            self.last_over[rule] = (start, end if end is not None else start + 1)
            return
        self.issues.append(ReaderIssue(rule=rule, message=message, start=start,
                                       end=end if end is not None else start + 1, path=path))

    def add_overflow(self, counts: dict[str, int], last: dict[str, tuple[int, int]]) -> None:
        """One closing issue per rule that went past the cap, with the exact number not listed."""
        for rule, (start, end) in last.items():
            more = counts[rule] - ISSUE_CAP
            self.issues.append(ReaderIssue(rule=rule, start=start, end=end, message=(
                f"{more:,} more {rule} issues in this file are not listed (the first {ISSUE_CAP:,} are; "
                "this one is the last)")))

    def describe(self, t: Tok) -> str:
        if t.kind == EOF:
            return "end of file"
        text = t.text if len(t.text) <= 40 else t.text[:37] + "..."
        return f'"{text}"' if t.kind == STR else f"'{text}'"

    def unexpected(self, expected: str, path: str = "", inside: str | None = None) -> None:
        """Report the token that is not ``expected``; at the end of the file, once, where it ends
        (``inside``: which block and how much of it was read, e.g. "frame 12 of 50")."""
        t = self.tok
        if t.kind == EOF:
            if not self.eof_reported:
                self.eof_reported = True
                inside = inside or self._within(path)
                if not self.data.strip(b" \t\r\n\x00"):
                    msg = f"the file is empty where {expected} was expected"
                elif inside:
                    msg = f"the file ends inside {inside} (where {expected} was expected)"
                else:
                    msg = f"the file ends where {expected} was expected"
                self.issue(R.UNEXPECTED_EOF, msg, max(0, len(self.data) - 1), len(self.data), path)
            return
        self.issue(R.UNEXPECTED_TOKEN, f"expected {expected}, found {self.describe(t)}", t.start, t.end, path)

    def _within(self, path: str) -> str | None:
        """Where the file ends, from the block being read and the record's path: "weight 3 of 12
        of mesh 0", "the joints block"."""
        if self.within is None:
            return None
        block, noun, declared = self.within
        m = re.search(r"\[(\d+)\]$", path)
        if m is None:
            return block
        of = f" of {declared}" if declared is not None else ""
        return f"{noun} {m.group(1)}{of} in {block}"

    def at_eof(self) -> bool:
        return self.tok.kind == EOF

    def is_kw(self, kw: str, t: Tok | None = None) -> bool:
        t = t or self.tok
        return t.kind in (NAME, STR) and t.text == kw

    def newline_before(self, t: Tok) -> bool:
        return b"\n" in self.data[self.prev_end:t.start] or b"\r" in self.data[self.prev_end:t.start]

    # ---------------------------------------------------------------- values
    def read_number(self, path: str, want_int: bool = False):
        """A number as ParseInt/ParseFloat read it (optional '-' token first).

        Returns (value, start, end, is_float) or None (issue reported, nothing consumed unless it was
        a number-like token).
        """
        t = self.tok
        start = t.start
        neg = False
        if t.kind == PUNCT and t.text == "-":
            nxt = self.lx.peek()
            if nxt.kind == NUM or is_nonfinite_name(nxt):
                self.advance()
                neg = True
                t = self.tok
        if t.kind == NUM:
            self.advance()
            v = t.value
            if t.bad:  # already reported by the lexer (or an octal warning)
                if isinstance(v, float) and not np.isfinite(v):
                    return float("nan"), start, t.end, True
            if neg and want_int and t.is_float:
                self.issue(R.INVALID_NUMBER, f"'-{t.text}' is a negative non-integer where the engine expects an "
                           "integer (it fails with 'expected integer')", start, t.end, path)
            return (-v if neg else v), start, t.end, t.is_float
        if is_nonfinite_name(t) or (t.kind == PUNCT and t.text in ("+", "++", "--", "+=", "-=")
                                    and self.lx.peek().kind == NUM):
            self.advance()
            if t.kind == PUNCT:
                nt = self.advance()
                self.issue(R.INVALID_NUMBER, f"'{t.text}{nt.text}': the engine does not accept a leading "
                           f"'{t.text}' on a number", start, nt.end, path)
                return float("nan"), start, nt.end, True
            self.issue(R.INVALID_NUMBER, f"'{'-' if neg else ''}{t.text}' is not a finite number; the engine "
                       "fails to load non-finite values", start, t.end, path)
            return float("nan"), start, t.end, True
        self.unexpected("an integer" if want_int else "a number", path)
        return None

    def scalar_int(self, keyword_offset: int, path: str) -> Scalar:
        got = self.read_number(path, want_int=True)
        if got is None:
            return Scalar(value=None, offset=self.tok.start, end=self.tok.end, keyword_offset=keyword_offset)
        v, s, e, is_float = got
        return Scalar(value=v, offset=s, end=e, keyword_offset=keyword_offset, is_float=is_float)

    def any_token_scalar(self, keyword_offset: int) -> Scalar:
        t = self.advance()
        return Scalar(value=t.text, offset=t.start, end=t.end, keyword_offset=keyword_offset)

    # ---------------------------------------------------------------- grammar helpers
    def expect_punct(self, p: str, path: str = "") -> bool:
        if self.tok.kind == PUNCT and self.tok.text == p:
            self.advance()
            return True
        self.unexpected(f"'{p}'", path)
        return False

    def keyword_int(self, kw: str, path: str, known: set[str]) -> Scalar | None:
        """``kw <int>``; when kw is missing, report once and leave the stream at the next known keyword."""
        if self.sync_to(kw, known, path):
            t = self.advance()
            return self.scalar_int(t.start, path)
        return None

    def sync_to(self, kw: str, known: set[str], path: str = "", limit: int = 64) -> bool:
        """True when the current token is ``kw``. Otherwise report it missing; skip unknown tokens
        (at most ``limit``) up to ``kw`` or another known keyword, consuming ``kw`` only if found."""
        if self.is_kw(kw):
            return True
        self.unexpected(f"'{kw}'", path)
        skipped = 0
        while not self.at_eof() and skipped < limit:
            if self.is_kw(kw):
                return True
            if self.tok.kind in (NAME, STR) and self.tok.text in known:
                return False
            if self.tok.kind == PUNCT and self.tok.text in ("{", "}"):
                return False
            self.advance()
            skipped += 1
        return False

    def open_block(self, kw: str, known: set[str], path: str) -> bool:
        """``kw {``. Returns True when the block body can be read."""
        found = self.sync_to(kw, known, path)
        if found:
            self.advance()
        if self.tok.kind == PUNCT and self.tok.text == "{":
            self.advance()
            return True
        if found:
            self.unexpected("'{'", path)
        return found

    def close_block(self, path: str, stop: set[str]) -> int:
        """Expect ``}``; on anything else report once and skip to the matching ``}`` or a stop keyword."""
        if self.tok.kind == PUNCT and self.tok.text == "}":
            end = self.tok.end
            self.advance()
            return end
        self.unexpected("'}'", path)
        while not self.at_eof():
            if self.tok.kind == PUNCT and self.tok.text == "}":
                end = self.tok.end
                self.advance()
                return end
            if self.tok.kind in (NAME, STR) and self.tok.text in stop:
                break
            self.advance()
        return self.prev_end

    # ---------------------------------------------------------------- the two paths
    def wants_fast(self, lo: int, hi: int) -> bool:
        return self.mode == "fast" or (self.mode == "auto" and hi - lo >= FAST_MIN_BYTES)

    def sections(self, lo: int, hi: int, fast_read: Callable[[int, int], object | None],
                 boundary: Callable[[int, int], int | None], token_read: Callable[[int, int], None],
                 add: Callable[[object], None]) -> None:
        """Read [lo, hi) in pieces of about FAST_CHUNK bytes cut at ``boundary`` (a record start in
        (at, hi), or None): ``fast_read(lo, hi)`` gives a result (passed to ``add``) or None; a
        failing piece is halved at a boundary down to FAST_SPLIT_MIN, and what still fails is read
        by ``token_read(lo, hi)`` (which adds its own results)."""
        pos = lo
        while pos < hi:
            cut = boundary(pos + FAST_CHUNK, hi) if hi - pos > FAST_CHUNK else None
            cut = hi if cut is None or not pos < cut < hi else cut
            self._piece(pos, cut, fast_read, boundary, token_read, add)
            pos = cut

    def _piece(self, lo, hi, fast_read, boundary, token_read, add) -> None:
        got = fast_read(lo, hi)
        if got is not None:
            self.read_path["fast"] += hi - lo
            add(got)
            return
        if hi - lo > FAST_SPLIT_MIN:
            mid = boundary(lo + (hi - lo) // 2, hi)
            if mid is not None and lo < mid < hi:
                self._piece(lo, mid, fast_read, boundary, token_read, add)
                self._piece(mid, hi, fast_read, boundary, token_read, add)
                return
        self.read_path["token"] += hi - lo
        self.seek(lo)
        token_read(lo, hi)

    # ---------------------------------------------------------------- rows
    def read_rows(self, layout: Layout, terminators: tuple[bytes, ...], path: str,
                  names: list[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Records of ``layout`` until a terminator keyword / '}' / EOF.

        Returns (values (n, fields) float64, offsets (n,) int64). Sections without names take the
        numpy fast path (see ``sections``); named records (joints, hierarchy) a per-line regex."""
        nnum = len(layout.fields)
        start = self.tok.start
        if self.at_eof():
            return np.zeros((0, nnum)), np.zeros(0, np.int64)
        vals, offs = [], []
        if self.mode != "token":
            end = self._section_end(start, terminators)
            got = self._fast_rows(layout, start, end, path, names, vals, offs)
            if got:
                self.seek(end)
                return self._stack(vals, offs, nnum)
        at = self.tok.start
        self._slow_rows(layout, path, vals, offs, names, None)
        self.read_path["token"] += max(0, self.tok.start - at)
        return self._stack(vals, offs, nnum)

    def _fast_rows(self, layout: Layout, start: int, end: int, path: str, names, vals, offs) -> bool:
        """Read [start, end) by the fast path (with token fall-back per piece); False when the section
        cannot take it at all (then the caller reads it by tokens)."""
        data = self.data
        int_cols = layout.int_positions
        if layout.named:
            line = data.rfind(b"\n", start, end) + 1
            # exporters' joints/hierarchy: one quoted-name record per line, '//' comments after it;
            # the '}' found by byte search must not sit in a comment, string or block comment
            if names is None or data.find(b"/*", start, end) >= 0 or data.find(b"/", max(line, start), end) >= 0 \
                    or data.find(b'"', max(line, start), end) >= 0:
                return False
            got = fast.parse_named_records(data, start, end, layout.grammar, int_cols)
            if got is None:
                return False
            self.read_path["fast"] += end - start
            names.extend(got[0])
            vals.append(got[1])
            offs.append(got[2])
            return True
        # the terminator found by byte search is a real token only if no comment or string could hide it
        if not self.wants_fast(start, end) or data.find(b"/", start, end) >= 0 or data.find(b'"', start, end) >= 0:
            return False
        classes = tuple(FAST_CLASS[g] for g in layout.grammar)
        kwb = layout.keyword.encode() if layout.keyword else None

        def fast_read(lo, hi):
            return fast.parse_records(data, lo, hi, classes, kwb, layout.skeleton, int_cols)

        def add(got):
            vals.append(got[0])
            offs.append(got[1])

        self.sections(start, end, fast_read, lambda at, hi: self._record_boundary(at, hi, kwb),
                      lambda lo, hi: self._slow_rows(layout, path, vals, offs, None, hi), add)
        return True

    @staticmethod
    def _stack(vals, offs, nnum):
        if not vals:
            return np.zeros((0, nnum)), np.zeros(0, np.int64)
        if len(vals) == 1 and isinstance(vals[0], np.ndarray):
            return vals[0], offs[0]
        v = np.concatenate([np.asarray(x, dtype=np.float64).reshape(-1, nnum) for x in vals])
        o = np.concatenate([np.asarray(x, dtype=np.int64).reshape(-1) for x in offs])
        return v, o

    def _section_end(self, start: int, terminators: tuple[bytes, ...]) -> int:
        """The first terminator after ``start`` (each search bounded by the best end so far)."""
        end = len(self.data)
        for t in terminators:
            e = self.data.find(t, start, end)
            if e >= 0:
                end = e
        return end

    def _record_boundary(self, at: int, hi: int, kw: bytes | None) -> int | None:
        """A byte offset in (at, hi) where a line begins with a record (keyword or '('); None when
        none is found within 1 MB."""
        probe = kw if kw else b"("
        i = self.data.find(b"\n", at, hi)
        while 0 <= i < hi:
            j = i + 1
            while j < hi and self.data[j] in (9, 32):
                j += 1
            if self.data.startswith(probe, j):
                return i + 1
            i = self.data.find(b"\n", j, hi)
            if i - at > (1 << 20):
                return None
        return None

    def _slow_rows(self, layout: Layout, path, vals, offs, names, limit):
        """Token-by-token records. A record that breaks is reported once and kept with NaN for the
        values that could not be read; reading resumes at the next record."""
        keyword = layout.keyword
        rows, roffs = [], []
        base = sum(len(v) for v in vals)
        while not self.at_eof() and (limit is None or self.tok.start < limit):
            t = self.tok
            if t.kind == PUNCT and t.text == "}":
                break
            if keyword:
                if not self.is_kw(keyword):
                    if t.kind in (NAME, STR) and t.text.startswith("num"):
                        break   # the next section
                    self.unexpected(f"'{keyword}'", f"{path}[{base + len(rows)}]")
                    self.advance()
                    self._skip_record(keyword, limit)
                    continue
            elif t.kind == NAME and t.text in _SECTION_WORDS:
                break
            row = [np.nan] * len(layout.fields)
            rpath = f"{path}[{base + len(rows)}]"
            start = t.start
            ok = self._record(layout.grammar, row, rpath, names)
            rows.append(row)
            roffs.append(start)
            if not ok:
                self._skip_record(keyword, limit)
                if self.tok.start == start and not self.at_eof():
                    self.advance()   # always make progress
        if rows:
            vals.append(np.asarray(rows, dtype=np.float64))
            offs.append(np.asarray(roffs, dtype=np.int64))

    def _record(self, grammar, row, rpath, names) -> bool:
        k = 0
        for el in grammar:
            t = self.tok
            if el == KW:
                self.advance()
            elif el == L_NAME:
                if t.kind == EOF or (t.kind == PUNCT and t.text in "(){}"):
                    self.unexpected("a joint name", rpath)
                    if names is not None:
                        names.append("")
                    return False
                self.advance()
                if names is not None:
                    names.append(t.text)
            elif el == L_NUM:
                got = self.read_number(rpath)
                if got is None:
                    return False
                row[k] = float(got[0])
                k += 1
            else:
                if not (t.kind == PUNCT and t.text == el):
                    self.unexpected(f"'{el}'", rpath)
                    return False
                self.advance()
        return True

    def _skip_record(self, keyword, limit):
        """Skip to the start of the next record: the keyword, a new line, or the section end."""
        while not self.at_eof() and (limit is None or self.tok.start < limit):
            t = self.tok
            if t.kind == PUNCT and t.text == "}":
                return
            if keyword and self.is_kw(keyword):
                return
            if t.kind == NAME and t.text in _SECTION_WORDS:
                return
            if not keyword and self.newline_before(t) and self.prev_end > 0:
                return
            if t.kind == PUNCT and t.text in _JUNK_CHARS:
                self._skip_junk_run(t, limit)
                continue
            self.advance()

    def _skip_junk_run(self, t: Tok, limit) -> None:
        """Skip a run of one-character punctuation on one line (``{{{{``) at once: what skipping it
        token by token would do, without lexing each (a hostile file is made of such runs)."""
        end = len(self.data) if limit is None else limit
        m = _JUNK_RUN.match(self.data, t.start, end)
        last = t.start + len(m.group().rstrip())
        required = max(self.required_end, last)
        self.seek(m.end())
        self.prev_end, self.required_end = last, required


_JUNK_CHARS = frozenset("{()[],;")
_JUNK_RUN = re.compile(rb"[{()\[\],; \t]+")
_SECTION_WORDS = {"numverts", "numtris", "numweights", "mesh", "shader", "joints", "hierarchy", "bounds",
                  "baseframe", "frame", "numMeshes", "numJoints", "numFrames", "camera", "cuts"}
