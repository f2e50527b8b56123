"""Building fixes: minimal, byte-exact edits, and new numbers in the file's own style.

A fix rewrites only the tokens it changes; every other byte (comments, whitespace, line endings,
the formatting of untouched numbers) stays as it was. New numbers follow the style of the exporter
that wrote the file (``NumberStyle.of``): id's Maya exporter writes up to 10 decimals with trailing
zeros stripped (``0.7071067691``, ``1``, ``-0.5``), the nemyax Blender exporter a fixed 10 decimals
(``1.0000000000``), der_ton's ``%f`` a fixed 6 (docs/engine.md §9).
"""
from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass
from decimal import ROUND_CEILING, ROUND_DOWN, ROUND_FLOOR, ROUND_HALF_EVEN, Context, Decimal, localcontext

from rules.base import Edit
from schemas.lexer import locate_token

_FLOAT = re.compile(rb"(?<![\w.])-?\d+\.(\d+)(?![\w.])")
_SAMPLE = 1 << 16
MAX_DECIMALS = 30       # a style never writes more (float64 holds 17 significant digits)
# exact decimal arithmetic for any finite float (up to 309 integer digits) at MAX_DECIMALS
_EXACT = Context(prec=400, Emax=999, Emin=-999)


@dataclass(frozen=True)
class NumberStyle:
    decimals: int          # digits after the point
    fixed: bool            # always that many (True) or trailing zeros stripped (False)

    @classmethod
    def of(cls, data: bytes, near: int = 0) -> "NumberStyle":
        """The style of the floats written around byte ``near`` (the start of the file by default)."""
        lo = max(0, near - _SAMPLE // 2)
        found = [len(m.group(1)) for m in _FLOAT.finditer(data, lo, lo + _SAMPLE)]
        if not found:
            return cls(10, False)
        counts = Counter(found)
        common, n = counts.most_common(1)[0]
        if n >= 0.9 * len(found) and common >= 2 and len(counts) <= 2:
            return cls(min(common, MAX_DECIMALS), True)
        return cls(min(10, max(found)), False)

    def format(self, value: float, rounding=ROUND_HALF_EVEN) -> bytes:
        """``value`` written in this style (``rounding`` decides the last digit: ROUND_FLOOR and
        ROUND_CEILING round outward for bounds)."""
        if not math.isfinite(value):
            raise ValueError("cannot write a non-finite number")
        with localcontext(_EXACT):
            q = Decimal(value).quantize(Decimal(1).scaleb(-self.decimals), rounding=rounding)
        if q == 0:
            q = abs(q)                      # never '-0'
        text = f"{q:.{self.decimals}f}"
        if not self.fixed and "." in text:
            text = text.rstrip("0").rstrip(".")
            if text in ("-0", ""):
                text = "0"
        return text.encode()

    def at_least(self, decimals: int) -> "NumberStyle":
        """This style with at least ``decimals`` digits where the style allows it (a stripped style
        writes as many as a value needs; a fixed one keeps its width)."""
        return self if self.fixed or self.decimals >= decimals else NumberStyle(min(decimals, MAX_DECIMALS), False)

    def floor(self, value: float) -> bytes:
        return self.format(value, ROUND_FLOOR)

    def ceil(self, value: float) -> bytes:
        return self.format(value, ROUND_CEILING)


def integer(value: int) -> bytes:
    return str(int(value)).encode()


def replace(start: int, end: int, text: bytes) -> Edit:
    return Edit(int(start), int(end), text)


def replace_token(data: bytes, record_offset: int, token: int, text: bytes) -> Edit:
    """Replace the ``token``-th token of the record that starts at ``record_offset``."""
    s, e = locate_token(data, int(record_offset), token)
    return Edit(s, e, text)


def replace_scalar(scalar, text: bytes) -> Edit:
    """Replace a header value (``schemas.blocks.Scalar``)."""
    return Edit(int(scalar.offset), int(scalar.end), text)


def line_of(data: bytes, offset: int) -> tuple[int, int]:
    """[start, end) of the whole line holding ``offset``, its line ending included."""
    start = data.rfind(b"\n", 0, offset) + 1
    nl = data.find(b"\n", offset)
    return start, (len(data) if nl < 0 else nl + 1)


def normalised_biases(style: NumberStyle, biases) -> list[bytes] | None:
    """Biases divided by their sum, written in ``style`` so that they sum to exactly 1 as written
    (the largest absorbs the rounding). None when they cannot be renormalised (a sum of 0 or a
    bias that is not positive)."""
    b = [float(x) for x in biases]
    total = sum(b)
    if not b or total <= 0 or any(not math.isfinite(x) or x <= 0 for x in b):
        return None
    with localcontext(_EXACT):
        step = Decimal(1).scaleb(-style.decimals)
        q = [(Decimal(x / total)).quantize(step, rounding=ROUND_HALF_EVEN) for x in b]
        big = max(range(len(q)), key=lambda k: q[k])
        q[big] = Decimal(1) - (sum(q) - q[big])
    if any(v <= 0 for v in q):
        return None
    return [_decimal(style, v) for v in q]


def _decimal(style: NumberStyle, v: Decimal) -> bytes:
    text = f"{v:.{style.decimals}f}"
    if not style.fixed and "." in text:
        text = text.rstrip("0").rstrip(".") or "0"
    return text.encode()


def unit_xyz(style: NumberStyle, xyz) -> list[bytes]:
    """x, y, z scaled to unit length, written in ``style`` rounded toward zero (so that x²+y²+z²
    stays at most 1 as written)."""
    x = [float(v) for v in xyz]
    n = math.sqrt(sum(v * v for v in x))
    return [style.format(v / n, ROUND_DOWN) for v in x]


def rescale(data: bytes, block, row: int, title: str):
    """The Fix that scales a record's qx qy qz to unit length (unsafe: the engine used the
    non-unit quaternion, whose matrix scales and skews)."""
    from rules.base import Fix
    style = NumberStyle.of(data, int(block.offsets[row])).at_least(6)
    new = unit_xyz(style, block.cols("qx", "qy", "qz")[row])
    return Fix(title, safe=False, edits=tuple(
        replace_token(data, block.offsets[row], block.TOKENS[f], t) for f, t in zip(("qx", "qy", "qz"), new)))
