"""The numpy fast path for row sections (verts, tris, weights, bounds, baseframe, frames).

A section is accepted here only when it is certain that the engine's lexer and grammar would read
it exactly as we do: only the expected bytes occur, every whitespace-separated token has the class
the record layout wants at its position, every number parses, is finite and has no leading zero.
Anything else (comments, strings, glued tokens such as ``(0.5``, ``- 5``, ``1.5E-05``, ``nan``,
hex or octal) makes the caller take the tolerant token parser for that piece, so the fast path
never changes what is reported, only how fast.
"""
from __future__ import annotations

import numpy as np

NUM, KW, OPEN, CLOSE, LBRACE, RBRACE = 1, 2, 3, 4, 5, 6
_DIGITS = b"0123456789"
_NUMERIC_BYTES = b"0123456789.-e"
_WS = b" \t\r\n\x0b\x0c"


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


_LUTS: dict[bytes | None, np.ndarray] = {}
_PUNCT_BLANK = bytes.maketrans(b"(){}", b"    ")


def token_starts(arr: np.ndarray) -> np.ndarray:
    """Start index of every run of bytes > 0x20."""
    ns = arr > 32
    st = np.flatnonzero(ns[1:] > ns[:-1])
    st += 1
    if arr.size and ns[0]:
        st = np.concatenate(([0], st))
    return st


def _numbers(blanked: bytes, expected: int) -> np.ndarray | None:
    if expected == 0:
        return np.zeros(0)
    try:
        nums = np.fromstring(blanked.translate(_PUNCT_BLANK), sep=" ")  # noqa: NPY201 - the C parser is the point
    except ValueError:
        return None
    if nums.size != expected or not np.isfinite(nums).all():
        return None
    return nums


_NOT_PUNCT = bytes(c for c in range(256) if c not in b"(){}")
_LZ = bytearray(b" " * 256)
for _c in b"123456789":
    _LZ[_c] = ord("1")
_LZ[ord("0")] = ord("0")
_LZ[ord(".")] = ord(".")
_LZ = bytes(_LZ)


def _leading_zero(region: bytes) -> bool:
    """True when some number starts with 0 followed by a digit (octal to the engine: slow path)."""
    if b"0" not in region:
        return False
    z = region.translate(_LZ)
    return b" 00" in z or b" 01" in z or z.startswith((b"00", b"01"))


def _exact_tokens(region: bytes, arr: np.ndarray, st: np.ndarray, cls: np.ndarray,
                  keyword: bytes | None) -> bool:
    """Keyword and punctuation tokens stand alone, and no such byte hides inside another token."""
    punct = region.translate(None, _NOT_PUNCT)
    for c, ln, byte in ((KW, len(keyword or b"x"), keyword), (OPEN, 1, b"("), (CLOSE, 1, b")"),
                        (LBRACE, 1, b"{"), (RBRACE, 1, b"}")):
        pos = st[cls == c]
        if byte is None:
            if pos.size:
                return False
            continue
        if (punct.count(byte) if ln == 1 else region.count(byte)) != pos.size:
            return False
        if pos.size:
            after = pos + ln
            inside = after < arr.size
            if (arr[after[inside]] > 32).any():
                return False
    return True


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


def _classify(region: bytes, blanked: bytes, keyword: bytes | None):
    allowed = _NUMERIC_BYTES + _WS + b"(){}"
    if blanked.translate(None, allowed) or not _exponents_ok(blanked):
        return None
    arr = np.frombuffer(region, np.uint8)
    st = token_starts(arr)
    lut = _LUTS.get(keyword)
    if lut is None:
        lut = _LUTS[keyword] = _lut(keyword)
    cls = lut[arr[st]]
    if not _exact_tokens(region, arr, st, cls, keyword) or _leading_zero(region):
        return None
    return arr, st, cls


def parse_records(data: bytes, lo: int, hi: int, layout: tuple[int, ...], keyword: bytes | None):
    """Parse data[lo:hi] as records of ``layout`` (token classes). Returns (values, offsets) or None.

    values: (rows, number of NUM tokens per record) float64; offsets: absolute byte offset of each
    record's first token.
    """
    region = data[lo:hi]
    blanked = region.replace(keyword, b" " * len(keyword)) if keyword else region
    got = _classify(region, blanked, keyword)
    if got is None:
        return None
    arr, st, cls = got
    width = len(layout)
    nrec = st.size // width
    if st.size != nrec * width:
        return None
    if nrec and not (cls.reshape(nrec, width) == np.asarray(layout, np.uint8)).all():
        return None
    nnum = layout.count(NUM)
    nums = _numbers(blanked, nrec * nnum)
    if nums is None:
        return None
    return nums.reshape(nrec, nnum), (st[::width] + lo).astype(np.int64)


def parse_frames(data: bytes, lo: int, hi: int):
    """Parse data[lo:hi] as a run of ``frame N { values }`` blocks.

    Returns (numbers float64 (F,), offsets (F,), brace offsets (F,), starts (F+1,), values) or None.
    """
    region = data[lo:hi]
    blanked = region.replace(b"frame", b"     ")
    got = _classify(region, blanked, b"frame")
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
    counts = closes - opens - 1            # values per frame
    total = int(counts.sum()) + nf         # plus the frame numbers
    nums = _numbers(blanked, total)
    if nums is None:
        return None
    # nums = [n0, v.., n1, v.., ...]: frame-number positions
    npos = np.concatenate(([0], np.cumsum(counts + 1)[:-1])).astype(np.int64)
    numbers = nums[npos]
    mask = np.ones(nums.size, bool)
    mask[npos] = False
    values = nums[mask]
    starts = np.concatenate(([0], np.cumsum(counts))).astype(np.int64)
    return numbers, (st[kw] + lo).astype(np.int64), (st[opens] + lo).astype(np.int64), starts, values
