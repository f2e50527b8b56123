"""The numpy fast path for row sections (verts, tris, weights, bounds, baseframe, frames).

A section is accepted here only when it is certain that the engine's lexer and grammar would read
it exactly as we do: only the expected bytes occur, every whitespace-separated token has the class
the record layout wants at its position, every number parses, is finite and has no leading zero.
Anything else (comments, strings, glued tokens such as ``(0.5``, ``- 5``, ``1.5E-05``, ``nan``,
hex or octal) makes the caller take the tolerant token parser for that piece, so the fast path
never changes what is reported, only how fast.
"""
from __future__ import annotations

import functools
import re

import numpy as np

NUM, KW, OPEN, CLOSE, LBRACE, RBRACE = 1, 2, 3, 4, 5, 6
_DIGITS = b"0123456789"
_NUMERIC_BYTES = b"0123456789.-e"
_WS = b" \t\r\n\x0b\x0c"


@functools.lru_cache(maxsize=None)
def _lut(keyword: bytes | None) -> np.ndarray:
    lut = np.zeros(256, np.uint8)
    for c in _DIGITS + b".-":
        lut[c] = NUM
    lut[ord("(")] = OPEN
    lut[ord(")")] = CLOSE
    lut[ord("{")] = LBRACE
    lut[ord("}")] = RBRACE
    if keyword:
        lut[keyword[0]] = KW
    return lut


_PUNCT_BLANK = bytes.maketrans(b"(){}", b"    ")


def token_starts(arr: np.ndarray) -> np.ndarray:
    """Start index of every run of bytes > 0x20."""
    ns = arr > 32
    st = np.flatnonzero(ns[1:] > ns[:-1])
    st += 1
    if arr.size and ns[0]:
        st = np.concatenate(([0], st))
    return st


def _numbers(blanked, expected: int, blank: bool = True) -> np.ndarray | None:
    if expected == 0:
        return np.zeros(0)
    try:
        nums = np.fromstring(blanked.translate(_PUNCT_BLANK) if blank else blanked, sep=" ")  # noqa: NPY201 - the C parser is the point
    except ValueError:
        return None
    if nums.size != expected or not np.isfinite(nums).all():
        return None
    return nums


def _leading_zero(arr: np.ndarray, st: np.ndarray, first: np.ndarray) -> bool:
    """True when a number starts with 0 followed by a digit (octal to the engine: slow path)."""
    if st.size == 0:
        return False
    last = arr.size - 1
    second = arr[np.minimum(st + 1, last)]
    digit2 = (second >= 48) & (second <= 57)
    if (digit2 & (first == 48)).any():
        return True
    neg0 = (first == 45) & (second == 48)          # '-0...'
    if neg0.any():
        third = arr[np.minimum(st[neg0] + 2, last)]
        return bool(((third >= 48) & (third <= 57)).any())
    return False


def _exponents_ok(blanked: bytes) -> bool:
    """Every 'e' sits inside a number as a lowercase exponent marker: digit/dot before, digit or '-' after."""
    if b"e" not in blanked:
        return True
    arr = np.frombuffer(blanked, np.uint8)
    pos = np.flatnonzero(arr == ord("e"))
    if pos[0] == 0 or pos[-1] + 1 >= arr.size:
        return False
    before, after = arr[pos - 1], arr[pos + 1]
    ok_b = ((before >= 48) & (before <= 57)) | (before == ord("."))
    ok_a = ((after >= 48) & (after <= 57)) | (after == ord("-"))
    return bool(ok_b.all() and ok_a.all())


_NUM_NO_E = b"0123456789.-"


def _skeleton_ok(region: bytes, keyword: bytes | None, record_text: bytes) -> bool:
    """With digits, dots, minus signs and whitespace deleted, the region must be exactly one record's
    skeleton (e.g. b"weight()") repeated. That pins every keyword, parenthesis and brace and rules
    out any other byte. An exponent's 'e' breaks the first comparison; only then are exponents
    checked one by one."""
    rest = region.translate(None, _NUM_NO_E + _WS)
    tpl = record_text.translate(None, _NUM_NO_E + _WS)
    n = len(rest) // len(tpl) if tpl else 0
    if tpl and len(rest) == n * len(tpl) and rest == tpl * n:
        return True
    rest = rest.translate(None, b"e")
    tpl = tpl.translate(None, b"e")
    n = len(rest) // len(tpl) if tpl else 0
    if not tpl or len(rest) != n * len(tpl) or rest != tpl * n:
        return False
    blanked = region.replace(keyword, b" " * len(keyword)) if keyword else region
    return _exponents_ok(blanked)


def _classify(region: bytes, keyword: bytes | None, record_text: bytes):
    """Token starts and classes of a region that can only be read one way."""
    if not _skeleton_ok(region, keyword, record_text):
        return None
    arr = np.frombuffer(region, np.uint8)
    st = token_starts(arr)
    lut = _lut(keyword)
    first = arr[st]
    cls = lut[first]
    if _leading_zero(arr, st, first):
        return None
    return arr, st, cls


def _alone(arr: np.ndarray, starts: np.ndarray, length: int) -> bool:
    """Tokens starting at ``starts`` end after ``length`` bytes (nothing glued after them)."""
    after = starts + length
    after = after[after < arr.size]
    return not (arr[after] > 32).any()


INT_MAX = 2 ** 31 - 1    # integers beyond this are wrapped by the engine: the token parser reads (and reports) them


def _ints_fit(values: np.ndarray) -> bool:
    return bool((np.abs(values) <= INT_MAX).all()) if values.size else True


def parse_records(data: bytes, lo: int, hi: int, layout: tuple[int, ...], keyword: bytes | None,
                  record_text: bytes, int_cols: tuple[int, ...] = ()):
    """Parse data[lo:hi] as records of ``layout`` (token classes). Returns (values, offsets) or None.
    ``int_cols``: the positions (among the numbers) of integer fields, which must fit in 32 bits.

    values: (rows, number of NUM tokens per record) float64; offsets: absolute byte offset of each
    record's first token. The structure is validated on token boundaries first; the numbers are then
    read by numpy's C parsers (loadtxt for one-record-per-line sections, fromstring otherwise).
    """
    region = data[lo:hi]
    got = _classify(region, keyword, record_text)
    if got is None:
        return None
    arr, st, cls = got
    width = len(layout)
    nrec = st.size // width
    if st.size != nrec * width:
        return None
    if nrec and not (cls.reshape(nrec, width) == np.asarray(layout, np.uint8)).all():
        return None
    grid = st.reshape(nrec, width)
    for col, c in enumerate(layout):
        if c != NUM and not _alone(arr, grid[:, col], len(keyword) if c == KW else 1):
            return None
    nnum = layout.count(NUM)
    offsets = (st[::width] + lo).astype(np.int64)
    if nrec == 0:
        return np.zeros((0, nnum)), offsets
    cols = tuple(i for i, c in enumerate(layout) if c == NUM)
    nums = None
    if nnum == width - (1 if keyword else 0) and keyword:      # keyword + integers only (tris)
        try:
            ints = np.fromstring(region.replace(keyword, b" " * len(keyword)), dtype=np.int64, sep=" ")
            if ints.size == nrec * nnum:
                nums = ints.astype(np.float64).reshape(nrec, nnum)
        except ValueError:
            nums = None
    if nums is None:
        nums = _loadtxt(region, cols, nrec, nnum)
    if nums is None:
        blanked = region.replace(keyword, b" " * len(keyword)) if keyword else region
        flat = _numbers(blanked, nrec * nnum)
        if flat is None:
            return None
        nums = flat.reshape(nrec, nnum)
    if not np.isfinite(nums).all() or not _ints_fit(nums[:, list(int_cols)]):
        return None
    return nums, offsets


def _loadtxt(region: bytes, cols: tuple[int, ...], nrec: int, nnum: int) -> np.ndarray | None:
    """numpy's C line reader: the fastest parse when every record sits on its own line."""
    import io
    import warnings

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            v = np.loadtxt(io.BytesIO(region), usecols=cols, comments=None, dtype=np.float64, ndmin=2)
    except (ValueError, IndexError):
        return None
    return v if v.shape == (nrec, nnum) else None


def parse_frames(data: bytes, lo: int, hi: int):
    """Parse data[lo:hi] as a run of ``frame N { values }`` blocks.

    Returns (numbers float64 (F,), offsets (F,), brace offsets (F,), starts (F+1,), values) or None.
    """
    region = data[lo:hi]
    got = _classify(region, b"frame", b"frame {}")
    if got is None:
        return None
    arr, st, cls = got
    kw = np.flatnonzero(cls == KW)
    opens = np.flatnonzero(cls == LBRACE)
    closes = np.flatnonzero(cls == RBRACE)
    nf = kw.size
    if nf == 0 or opens.size != nf or closes.size != nf:
        return None
    # layout per frame: KW NUM LBRACE NUM* RBRACE, frames back to back
    if not ((opens == kw + 2).all() and (closes > opens).all()):
        return None
    if not (kw[1:] == closes[:-1] + 1).all() or kw[0] != 0 or closes[-1] != st.size - 1:
        return None
    if int((cls == NUM).sum()) != st.size - 3 * nf:
        return None
    if not (_alone(arr, st[kw], 5) and _alone(arr, st[opens], 1) and _alone(arr, st[closes], 1)):
        return None
    counts = closes - opens - 1            # values per frame
    total = int(counts.sum()) + nf         # plus the frame numbers
    # blank the keywords and braces in place (their positions are known now) and parse the rest
    buf = bytearray(region)
    view = np.frombuffer(buf, np.uint8)
    view[(st[kw][:, None] + np.arange(5)).ravel()] = 32
    view[st[opens]] = 32
    view[st[closes]] = 32
    nums = _numbers(bytes(buf), total, blank=False)
    if nums is None:
        return None
    # nums = [n0, v.., n1, v.., ...]: frame-number positions
    npos = np.concatenate(([0], np.cumsum(counts + 1)[:-1])).astype(np.int64)
    numbers = nums[npos]
    if not _ints_fit(numbers):
        return None
    mask = np.ones(nums.size, bool)
    mask[npos] = False
    values = nums[mask]
    starts = np.concatenate(([0], np.cumsum(counts))).astype(np.int64)
    return numbers, (st[kw] + lo).astype(np.int64), (st[opens] + lo).astype(np.int64), starts, values


# ---- named records (joints, hierarchy): one record per line, checked by a regex per line --------
_NUM_RE = rb"-?(?!0\d)(?:\d+(?:\.\d*)?|\.\d+)(?:e[-+]?\d+)?"
_GAP = rb"(?:[ \t]*(?://[^\n]*)?\r?\n)*"          # blank and comment-only lines between records
@functools.lru_cache(maxsize=None)
def _line_re(layout: tuple[str, ...]) -> re.Pattern:
    """A line holding exactly one record of ``layout`` ("name", "num", "(", ")") and an optional
    trailing // comment. Names must be quoted (no string concatenation, no path-like names)."""
    parts = []
    for i, el in enumerate(layout):
        if el == "name":
            tok = rb'"([^"\r\n\x00]*)"'
        elif el == "num":
            tok = b"(" + _NUM_RE + b")"
        else:
            tok = re.escape(el.encode())
        parts.append(tok)
    body = b""
    for i, tok in enumerate(parts):
        if i:
            punct = layout[i] in ("(", ")") or layout[i - 1] in ("(", ")")
            body += rb"[ \t]*" if punct else rb"[ \t]+"
        body += tok
    return re.compile(_GAP + rb"[ \t]*(" + body + rb")[ \t]*(?://[^\n]*)?(?:\r?\n|$)")


def parse_named_records(data: bytes, lo: int, hi: int, layout: tuple[str, ...], int_cols: tuple[int, ...] = ()):
    """Records with a quoted name, one per line (the exporters' layout), read line by line with a
    regex that admits exactly what the engine's lexer reads the same way. Returns
    (names, values (rows, nums), offsets) or None when any line is not of that form."""
    pat = _line_re(layout)
    nnum = layout.count("num")
    names: list[str] = []
    rows: list[list[float]] = []
    offs: list[int] = []
    pos = lo
    while pos < hi:
        m = pat.match(data, pos, hi)
        if m is None:
            rest = data[pos:hi]
            if rest.strip(b" \t\r\n") == b"" or _only_comments(rest):
                break
            return None
        g = m.groups()
        names.append(g[1].decode("utf-8", "replace"))
        vals = [float(x) for x in g[2:]]
        if len(vals) != nnum:
            return None
        rows.append(vals)
        offs.append(m.start(1))
        pos = m.end()
    values = np.asarray(rows, dtype=np.float64).reshape(len(rows), nnum)
    if not np.isfinite(values).all() or not _ints_fit(values[:, list(int_cols)]):
        return None
    return names, values, np.asarray(offs, dtype=np.int64)


def _only_comments(rest: bytes) -> bool:
    return all(not ln.strip() or ln.strip().startswith(b"//") for ln in rest.splitlines())
