"""A lexer that reads MD5 text the way id Tech 4's idLexer does (docs/engine.md §1).

* whitespace is every byte <= 0x20; a NUL ends the script for the engine (recorded here);
  bytes >= 0x80 outside strings are skipped as whitespace (signed-char builds) and recorded;
* ``//`` line comments and ``/* */`` block comments (a nested ``/*`` draws the engine's warning);
* ``"strings"`` without escapes; a newline or EOF before the closing quote is a load error;
* numbers: decimal, ``0x`` hex, ``0b`` binary, leading-zero octal; a ``-`` is never part of a
  number (it is a separate punctuation token); only a lowercase ``e`` starts an exponent;
  ``1.#QNAN``-style values, a second dot, an uppercase exponent and a decimal comma are load errors;
* names (with path characters ``/ \\ : .``) and the default punctuation table; any other byte
  (``@``, backtick, DEL) is the engine's fatal ``unknown punctuation``.

Issues are reported with the catalogue rule name that describes them.
"""
from __future__ import annotations

import math
import re

from schemas.issues import R

NUM, STR, LIT, NAME, PUNCT, EOF = "number", "string", "literal", "name", "punct", "eof"

_PUNCT = (rb">>=|<<=|\.\.\.|\#\#|\#@|&&|\|\||>=|<=|==|!=|\*=|/=|%=|\+=|-=|\+\+|--|&=|\|=|\^=|>>|<<|->|::"
          rb"|[;,(){}\[\]+\-*%=&|^~!?<>#$]")
_MASTER = re.compile(
    rb"(?P<ws>[\x01-\x20]+)"
    rb"|(?P<lc>//[^\n]*)"
    rb"|(?P<bc>/\*)"
    rb"|(?P<num>(?:0[xX][0-9A-Fa-f]*|0[bB][01]*|(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:e[-+]?[0-9]+)?)"
    rb"(?P<bad>\.[0-9.]*|E[-+]?[0-9]*|,[0-9]+|\#[A-Za-z]*[0-9]*)?[fFlLuU]*)"
    rb'|(?P<str>")'
    rb"|(?P<lit>')"
    rb"|(?P<name>[A-Za-z_/\\:.][A-Za-z0-9_/\\:.]*)"
    rb"|(?P<punct>" + _PUNCT + rb")"
    rb"|(?P<nul>\x00+)"
    rb"|(?P<high>[\x80-\xff]+)"
    rb"|(?P<other>.)",
    re.S,
)

ISSUE_CAP = 1000   # issues listed per rule and file by the lexer and the reader; the rest are counted

NONFINITE_NAMES = {"nan", "inf", "infinity", "ind", "qnan", "snan"}
_TOKEN_GROUPS = frozenset(("num", "str", "lit", "name", "punct"))


class Tok:
    __slots__ = ("kind", "start", "end", "text", "value", "is_float", "bad")

    def __init__(self, kind, start, end, text, value=None, is_float=False, bad=None):
        # bad: the rule the lexer reported for this number token (None when it is fine)
        self.kind = kind
        self.start = start
        self.end = end
        self.text = text
        self.value = value
        self.is_float = is_float
        self.bad = bad

    def __repr__(self):  # pragma: no cover - debugging aid
        return f"Tok({self.kind},{self.text!r}@{self.start})"


FLT_MAX = 3.4028234663852886e38     # the engine reads floats into 32-bit floats (ParseFloat)
_MOD = 1 << 32


def engine_int(v: int) -> int:
    """An integer token as ``ParseInt`` returns it: idToken accumulates the digits in an unsigned
    long and ``GetIntValue`` casts it to a 32-bit int, so only the low 32 bits count, signed."""
    v %= _MOD
    return v - _MOD if v >= 1 << 31 else v


def _mod32(digits: str, base: int) -> int:
    """``int(digits, base) mod 2**32`` in linear time, for any number of digits."""
    if base in (2, 8, 16):      # the low 32 bits are the last few digits
        keep = {2: 32, 8: 11, 16: 8}[base]
        return int(digits[-keep:], base) % _MOD if digits else 0
    v = 0
    for i in range(0, len(digits), 18):
        chunk = digits[i:i + 18]
        v = (v * 10 ** len(chunk) + int(chunk)) % _MOD
    return v


def _integer(core: str, base: int, skip: int):
    """(value as the engine reads it, overflow message or None) of an integer token."""
    digits = core[skip:]
    if not digits:
        return 0, None
    exact = int(digits, base) if len(digits) < 200 else None
    if exact is not None and exact < 1 << 31:
        return exact, None
    v = engine_int(_mod32(digits, base))
    shown = core if len(core) <= 40 else core[:37] + "..."
    return v, f"integer {shown} does not fit in 32 bits: the engine keeps the low 32 bits and reads {v}"


def _number(text: str):
    """(value, is_float, rule, message) for a number token as the engine reads it; ``rule`` names
    what is wrong with it (None when nothing is)."""
    core = text.rstrip("fFlLuU") if text[:2] not in ("0x", "0X") else text.rstrip("lLuU")
    low = core.lower()
    if low.startswith("0x") or low.startswith("0b"):
        v, over = _integer(core, 16 if low[1] == "x" else 2, 2)
        return v, False, (R.INTEGER_OVERFLOW if over else None), over
    if len(core) > 1 and core[0] == "0" and core.isdigit():
        if set(core) <= set("01234567"):
            v, over = _integer(core, 8, 1)
            return v, False, R.LEADING_ZERO_NUMBER, f"'{text}' is read as the octal number {v}"
        return int(core[0]), False, R.LEADING_ZERO_NUMBER, f"'{text}' is not a valid octal number; the engine splits it"
    if "." in core or "e" in core:
        v = float(core)
        if not math.isfinite(v) or abs(v) > FLT_MAX:
            return float("nan"), True, R.INVALID_NUMBER, f"invalid number '{text}': out of the range of a float"
        return v, True, None, None
    v, over = _integer(core, 10, 0)
    return v, False, (R.INTEGER_OVERFLOW if over else None), over


class Lexer:
    """Token stream over ``data[pos:end]`` with engine-faithful classes and recorded issues."""

    def __init__(self, data: bytes, pos: int = 0, end: int | None = None, concat_strings: bool = False,
                 record: bool = True):
        self.data = data
        self.pos = pos
        self.end = len(data) if end is None else end
        self.concat = concat_strings
        self.record = record
        self.issues: list[tuple[str, str, int, int]] = []
        self.nuls: list[int] = []
        self.directives: list[int] = []   # offsets of '//' comments that mention "md5lint:"
        self.counts: dict[str, int] = {}
        self.last_over: dict[str, tuple[int, int]] = {}
        self._peeked: Tok | None = None

    def issue(self, rule: str, msg: str, start: int, end: int):
        if self.record:
            n = self.counts[rule] = self.counts.get(rule, 0) + 1
            if n <= ISSUE_CAP:   # hostile input: list the first ones, count the rest
                self.issues.append((rule, msg, start, end))
            else:
                self.last_over[rule] = (start, end)

    def peek(self) -> Tok:
        if self._peeked is None:
            self._peeked = self._read()
        return self._peeked

    def next(self) -> Tok:
        t = self.peek()
        self._peeked = None
        return t

    def _read(self) -> Tok:
        data, end, match = self.data, self.end, _MASTER.match
        while True:
            pos = self.pos
            if pos >= end:
                return Tok(EOF, end, end, "")
            m = match(data, pos, end)
            g = m.lastgroup
            self.pos = m.end()
            if g == "ws":
                continue
            if g in _TOKEN_GROUPS:
                return self._token(g, m, pos)
            self._trivia(g, m, pos)

    def _token(self, g: str, m, pos: int) -> Tok:
        text = m.group().decode("latin-1")
        if g == "num":
            return self._number_token(m, pos, text)
        if g == "str" or g == "lit":
            return self._string(pos, '"' if g == "str" else "'")
        return Tok(NAME if g == "name" else PUNCT, pos, m.end(), text)

    def _trivia(self, g: str, m, pos: int) -> None:
        """What is not a token: comments, NULs, non-ASCII bytes and bytes the engine rejects."""
        if g == "lc":
            if self.data.find(b"md5lint:", pos, self.pos) >= 0:
                self.directives.append(pos)
        elif g == "bc":
            self._block_comment(pos)
        elif g == "nul":
            self.nuls.append(pos)
        elif g == "high":
            self.issue(R.NON_ASCII_CHARACTER,
                       f"{m.end() - pos} non-ASCII byte(s) outside a string (skipped as whitespace on "
                       "signed-char builds, rejected by other loaders)", pos, m.end())
        else:   # other: a byte the engine's lexer rejects
            text = m.group().decode("latin-1")
            self.issue(R.INVALID_CHARACTER, f"byte 0x{self.data[pos]:02x} ({text!r}) is not valid outside a string "
                       "(the engine fails with 'unknown punctuation')", pos, pos + 1)

    def _block_comment(self, pos: int) -> None:
        data, end = self.data, self.end
        close = data.find(b"*/", pos + 2, end)
        if close < 0:
            self.issue(R.UNTERMINATED_COMMENT, "'/*' comment is never closed; the engine skips the rest of the file",
                       pos, pos + 2)
            self.pos = end
            return
        nested = data.find(b"/*", pos + 2, close)
        if nested >= 0:
            self.issue(R.NESTED_COMMENT, "'/*' inside a block comment (comments do not nest; the first '*/' ends it)",
                       nested, nested + 2)
        self.pos = close + 2

    def _number_token(self, m, pos: int, text: str) -> Tok:
        if m.group("bad"):
            value, is_float = float("nan"), True
            rule, msg = R.INVALID_NUMBER, f"invalid number '{text}': {self._bad_reason(m.group('bad'), text)}"
        else:
            value, is_float, rule, msg = _number(text)
        if rule is not None:
            self.issue(rule, msg, pos, m.end())
        return Tok(NUM, pos, m.end(), text, value, is_float, rule)

    @staticmethod
    def _bad_reason(bad: bytes, text: str) -> str:
        c = bad[:1]
        if c == b".":
            return "more than one dot in number"
        if c == b"E":
            return "uppercase exponent 'E' (the engine only reads a lowercase 'e')"
        if c == b",":
            return "decimal comma (the engine needs a '.')"
        return "not a finite number (the engine fails with 'parsed …')"

    def _string(self, pos: int, q: str) -> Tok:
        data, end = self.data, self.end
        qb = q.encode()
        close = data.find(qb, pos + 1, end)
        nl = data.find(b"\n", pos + 1, close if close >= 0 else end)
        if close < 0 or nl >= 0:
            stop = nl if nl >= 0 else end
            why = "newline inside string" if nl >= 0 else "missing trailing quote"
            self.issue(R.UNTERMINATED_STRING, f"string is never closed ({why})", pos, stop)
            self.pos = stop
            text = data[pos + 1:stop].rstrip(b"\r").decode("utf-8", "replace")
            return Tok(STR if q == '"' else LIT, pos, stop, text, text)
        self.pos = close + 1
        nul = data.find(b"\x00", pos + 1, close)
        if nul >= 0:
            self.issue(R.INVALID_CHARACTER, "NUL byte inside a string: the engine stops reading the file here "
                       "(it fails with 'missing trailing quote')", nul, nul + 1)
        text = data[pos + 1:close].decode("utf-8", "replace")
        tok = Tok(STR if q == '"' else LIT, pos, close + 1, text, text)
        if q == '"' and self.concat:
            nxt = self.peek_raw_string()
            while nxt is not None:
                tok = Tok(STR, pos, nxt.end, tok.text + nxt.text, tok.text + nxt.text)
                self.issue(R.STRING_CONCATENATION, "adjacent quoted strings are joined into one by the mesh lexer",
                           nxt.start, nxt.end)
                nxt = self.peek_raw_string()
        return tok

    def peek_raw_string(self) -> Tok | None:
        save = self.pos
        saved_issues = len(self.issues)
        saved_concat = self.concat
        self.concat = False
        t = self._read()
        self.concat = saved_concat
        if t.kind == STR:
            return t
        self.pos = save
        del self.issues[saved_issues:]
        return None


def is_nonfinite_name(tok: Tok) -> bool:
    return tok.kind == NAME and tok.text.lower().lstrip("-") in NONFINITE_NAMES


def token_spans(data: bytes, offset: int, n: int) -> list[tuple[int, int]]:
    """Byte spans of the first ``n`` tokens from ``offset`` (as ``locate_token`` counts them), in one pass."""
    lx = Lexer(data, offset, record=False)
    out: list[tuple[int, int]] = []
    while len(out) < n:
        t = lx.next()
        if t.kind == EOF:
            break
        start = t.start
        if t.kind == PUNCT and t.text == "-" and lx.peek().kind == NUM:
            t = lx.next()
        out.append((start, t.end))
    return out


class TokenLocator:
    """``locate_token`` for many findings in one file: the tokens lexed from a record's offset are
    kept, so the k-th token of a record already seen costs no re-lexing (a frame with thousands of
    findings is lexed once, not once per finding). Bounded: the most recent records only."""

    KEEP = 64

    def __init__(self, data: bytes):
        self.data = data
        self._records: dict[int, tuple[Lexer, list[tuple[int, int]]]] = {}

    def locate(self, offset: int, k: int) -> tuple[int, int]:
        got = self._records.get(offset)
        if got is None:
            if len(self._records) >= self.KEEP:
                self._records.pop(next(iter(self._records)))
            got = self._records[offset] = (Lexer(self.data, offset, record=False), [])
        lx, spans = got
        while len(spans) <= k:
            t = lx.next()
            if t.kind == EOF:
                return offset, offset + 1
            start = t.start
            if t.kind == PUNCT and t.text == "-" and lx.peek().kind == NUM:
                t = lx.next()
            spans.append((start, t.end))
        return spans[k]


def locate_token(data: bytes, offset: int, k: int) -> tuple[int, int]:
    """Byte span of the k-th token (0-based) of the record starting at ``offset``.

    A '-' followed by a number counts as one token, with the span covering both.
    """
    lx = Lexer(data, offset, record=False)
    i = 0
    while True:
        t = lx.next()
        if t.kind == EOF:
            return offset, offset + 1
        start = t.start
        if t.kind == PUNCT and t.text == "-" and lx.peek().kind == NUM:
            t = lx.next()
        if i == k:
            return start, t.end
        i += 1
