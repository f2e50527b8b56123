"""Single-defect mutants of valid MD5 files, each with the rule that must report it.

``mutants(data, kind, seed)`` yields ``Mutant(name, rule, data)``: one defect planted in a copy of
``data`` (a valid md5mesh or md5anim) by one mutation class. ``extra_findings(original, mutant)``
counts the diagnostics of the mutant that are neither of the expected rule nor in the original's
report: one defect should give one diagnostic (two at most where the engine itself would report
two). Used by tests/rules/test_cascades.py and the fix property test.
"""
from __future__ import annotations

import random
import re
from collections import Counter
from dataclasses import dataclass
from typing import Callable, Iterator


@dataclass(frozen=True)
class Mutant:
    name: str         # the mutation class
    rule: str         # the rule that must report it
    data: bytes


_RECORD = {"md5mesh": (b"vert", b"tri", b"weight"), "md5anim": (b"frame",)}


def _lines(data: bytes, start: bytes) -> list[int]:
    """Byte offsets of the lines that start (after whitespace) with ``start``."""
    return [m.start(1) for m in re.finditer(rb"(?m)^[ \t]*(" + re.escape(start) + rb")(?![\w])", data)]


def _line_span(data: bytes, at: int) -> tuple[int, int]:
    s = data.rfind(b"\n", 0, at) + 1
    e = data.find(b"\n", at)
    return s, (len(data) if e < 0 else e + 1)


def _numbers_in(data: bytes, s: int, e: int) -> list[tuple[int, int]]:
    return [(m.start(), m.end()) for m in re.finditer(rb"(?<![\w.])-?\d+(?:\.\d+)?(?![\w.])", data[s:e])]


def _replace(data: bytes, s: int, e: int, new: bytes) -> bytes:
    return data[:s] + new + data[e:]


# ---- mutation classes: (name, rule, applies to, function(data, rng) -> bytes | None) ---------------

def _truncate(data, rng):
    body = data.find(b"{")
    return data[: rng.randrange(body + 1, len(data) - 2)] if body > 0 else None


def _unclosed_comment(data, rng):
    """A '/*' at the start of a line in the body (the rest of the file becomes a comment)."""
    body = data.find(b"{")
    starts = [m.start(1) for m in re.finditer(rb"(?m)^[ \t]*(\S)", data) if m.start(1) > body > 0]
    if not starts:
        return None
    at = rng.choice(starts)
    return _replace(data, at, at, b"/* ")


def _keyword_case(word: bytes):
    def mutate(data, rng):
        at = _lines(data, word)
        if not at:
            return None
        i = rng.choice(at)
        return _replace(data, i, i + len(word), word.capitalize())
    return mutate


def _record_field(word: bytes, field: int, value: Callable[[random.Random, bytes], bytes]):
    """Replace the ``field``-th number of a random ``word`` record."""
    def mutate(data, rng):
        at = _lines(data, word)
        if not at:
            return None
        s, e = _line_span(data, rng.choice(at))
        nums = _numbers_in(data, s, e)
        if len(nums) <= field:
            return None
        a, b = nums[field]
        return _replace(data, s + a, s + b, value(rng, data[s + a:s + b]))
    return mutate


def _count(word: bytes, delta: int):
    def mutate(data, rng):
        m = list(re.finditer(rb"\b" + re.escape(word) + rb"[ \t]+(\d+)", data))
        if not m:
            return None
        g = rng.choice(m)
        n = int(g.group(1)) + delta
        return _replace(data, g.start(1), g.end(1), str(max(1, n)).encode()) if n >= 1 else None
    return mutate


def _drop_record(word: bytes):
    def mutate(data, rng):
        at = _lines(data, word)
        if len(at) < 2:
            return None
        s, e = _line_span(data, rng.choice(at[:-1]))
        return data[:s] + data[e:]
    return mutate


def _stray(byte: bytes, where: bytes):
    def mutate(data, rng):
        at = _lines(data, where)
        if not at:
            return None
        s, e = _line_span(data, rng.choice(at))
        mid = s + (e - s) // 2
        while mid < e and data[mid:mid + 1] != b" ":
            mid += 1
        return _replace(data, mid, mid, b" " + byte)
    return mutate


def _unterminated_string(data, rng):
    m = list(re.finditer(rb'"[^"\n]*"', data))
    if not m:
        return None
    g = rng.choice(m)
    return _replace(data, g.end() - 1, g.end(), b"")


def _parent_after_child(data, rng):
    m = list(re.finditer(rb'(?m)^[ \t]*"[^"]*"[ \t]+(\d+)', data))
    if len(m) < 3:
        return None
    i = rng.randrange(1, len(m) - 1)
    return _replace(data, m[i].start(1), m[i].end(1), str(rng.randrange(i + 1, len(m))).encode())


def _duplicate_name(data, rng):
    m = list(re.finditer(rb'(?m)^[ \t]*"([^"]*)"', data))
    if len(m) < 3:
        return None
    i = rng.randrange(2, len(m))
    return _replace(data, m[i].start(1), m[i].end(1), m[1].group(1))


def _invert_bounds(data, rng):
    s = data.find(b"bounds {")
    if s < 0:
        return None
    lines = _lines(data[s:data.find(b"}", s)], b"(")
    if not lines:
        return None
    ls, le = _line_span(data, s + rng.choice(lines))
    nums = _numbers_in(data, ls, le)
    if len(nums) != 6:
        return None
    (a0, a1), (b0, b1) = nums[0], nums[3]
    lo, hi = data[ls + a0:ls + a1], data[ls + b0:ls + b1]
    if float(lo) == float(hi):
        return None
    out = _replace(data, ls + b0, ls + b1, lo)
    return _replace(out, ls + a0, ls + a1, hi)


def _drop_frame_value(data, rng):
    at = _lines(data, b"frame")
    if not at:
        return None
    i = rng.choice(at)
    brace = data.find(b"{", i)
    close = data.find(b"}", brace)
    nums = _numbers_in(data, brace, close)
    if not nums:
        return None
    a, b = rng.choice(nums)
    return _replace(data, brace + a, brace + b, b"")


CLASSES: list[tuple[str, str, tuple[str, ...], Callable]] = [
    ("truncate", "unexpected-eof", ("md5mesh", "md5anim"), _truncate),
    ("unclosed-comment", "unterminated-comment", ("md5mesh", "md5anim"), _unclosed_comment),
    ("Weight", "unexpected-token", ("md5mesh",), _keyword_case(b"weight")),
    ("Vert", "unexpected-token", ("md5mesh",), _keyword_case(b"vert")),
    ("Tri", "unexpected-token", ("md5mesh",), _keyword_case(b"tri")),
    ("Frame", "unexpected-token", ("md5anim",), _keyword_case(b"frame")),
    ("nan-bias", "invalid-number", ("md5mesh",), _record_field(b"weight", 2, lambda r, t: b"nan")),
    ("E-exponent", "invalid-number", ("md5mesh",), _record_field(b"weight", 3, lambda r, t: b"1.5E-05")),
    ("octal-index", "leading-zero-number", ("md5mesh",), _record_field(b"weight", 0, lambda r, t: b"0" + t if t != b"0" else b"010")),
    ("stray-at", "invalid-character", ("md5mesh", "md5anim"), _stray(b"@", b"(")),
    ("unterminated-string", "unterminated-string", ("md5mesh", "md5anim"), _unterminated_string),
    ("numverts+1", "vert-count-mismatch", ("md5mesh",), _count(b"numverts", 1)),
    ("numtris-1", "tri-count-mismatch", ("md5mesh",), _count(b"numtris", -1)),
    ("numweights+1", "weight-count-mismatch", ("md5mesh",), _count(b"numweights", 1)),
    ("numFrames+1", "frame-count-mismatch", ("md5anim",), _count(b"numFrames", 1)),
    ("drop-tri", "tri-count-mismatch", ("md5mesh",), _drop_record(b"tri")),
    ("drop-weight", "weight-count-mismatch", ("md5mesh",), _drop_record(b"weight")),
    ("vert-index", "element-index-mismatch", ("md5mesh",), _record_field(b"vert", 0, lambda r, t: b"77777")),
    ("frame-number", "frame-number-mismatch", ("md5anim",), _record_field(b"frame", 0, lambda r, t: b"99999")),
    ("tri-corner", "tri-index-out-of-range", ("md5mesh",), _record_field(b"tri", 2, lambda r, t: b"999999")),
    ("weight-joint", "weight-joint-out-of-range", ("md5mesh",), _record_field(b"weight", 1, lambda r, t: b"9999")),
    ("bias-half", "weight-sum-not-one", ("md5mesh",), _record_field(b"weight", 2, lambda r, t: b"0.5")),
    ("parent-after-child", "parent-after-child", ("md5mesh", "md5anim"), _parent_after_child),
    ("duplicate-name", "duplicate-joint-name", ("md5mesh", "md5anim"), _duplicate_name),
    ("inverted-bounds", "inverted-bounds", ("md5anim",), _invert_bounds),
    ("drop-frame-value", "frame-component-count-mismatch", ("md5anim",), _drop_frame_value),
]


def mutants(data: bytes, kind: str, seed: int = 0, per_class: int = 1) -> Iterator[Mutant]:
    rng = random.Random(seed)
    for name, rule, kinds, fn in CLASSES:
        if kind not in kinds:
            continue
        for _ in range(per_class):
            out = fn(data, rng)
            if out is not None and out != data:
                yield Mutant(name, rule, out)


def extra_findings(original: list, mutant: list, rule: str) -> list:
    """The mutant's diagnostics beyond those of ``rule`` and beyond the original's (per rule, by
    count: a deleted record renumbers the paths of the original's findings after it)."""
    had = Counter(d.rule for d in original)
    out = []
    for d in mutant:
        if d.rule == rule:
            continue
        if had[d.rule] > 0:
            had[d.rule] -= 1
            continue
        out.append(d)
    return out
