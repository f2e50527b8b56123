"""Shared md5anim analyses: hierarchy flags, component spans and per-joint bits.

Cached on the LintContext with ``ctx.shared``; vectorised over the hierarchy rows.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from schemas.blocks import engine_ints

BIT_NAMES = ("Tx", "Ty", "Tz", "Qx", "Qy", "Qz")


@dataclass(frozen=True)
class Spans:
    """The animated-component span [start, start + popcount) of every hierarchy joint."""

    flags: np.ndarray      # int64 as the engine reads it (truncated)
    start: np.ndarray      # int64 startIndex
    bits: np.ndarray       # bool (joints, 6): flags & 63, bit k = BIT_NAMES[k]
    pop: np.ndarray        # int64 popcount of flags & 63
    readable: np.ndarray   # bool: flags and startIndex are finite numbers
    flags_valid: np.ndarray  # bool: readable and 0 <= flags <= 63


def spans(ctx) -> Spans | None:
    """Spans of the md5anim hierarchy, or None when there is no hierarchy block."""

    def compute():
        h = getattr(ctx.doc, "hierarchy", None)
        if h is None:
            return None
        f_raw, s_raw = h.col("flags"), h.col("start")
        readable = np.isfinite(f_raw) & np.isfinite(s_raw)
        flags, start = engine_ints(f_raw), engine_ints(s_raw)
        bits = ((flags[:, None] >> np.arange(6)) & 1).astype(bool)
        return Spans(flags, start, bits, bits.sum(axis=1).astype(np.int64), readable,
                     readable & (flags >= 0) & (flags <= 63))

    return ctx.shared("anim.spans", compute)


def num_animated_components(ctx) -> int | None:
    s = getattr(ctx.doc, "num_animated_components", None)
    return s.int_value if s is not None else None


def joint_label(names: list[str], i: int) -> str:
    name = names[i] if i < len(names) else "?"
    return f"joint {i} ({name!r})"


def bit_names(flags: int) -> str:
    return " ".join(n for k, n in enumerate(BIT_NAMES) if flags >> k & 1) or "none"


def contiguous_layout_fix(ctx):
    return ctx.shared("anim.contiguous_layout_fix", lambda: _contiguous_layout_fix(ctx))


def _contiguous_layout_fix(ctx):
    """The Fix that gives every joint the span id's and Blender's exporters write: animated joints'
    components back to back in joint order, static joints startIndex 0. Offered only when the flags,
    numAnimatedComponents and every frame agree on how many values there are; unsafe, because the
    file does not say which values were meant for which joint. None when it changes nothing."""
    from rules._shared.fixes import integer, replace_token
    from rules.base import Fix
    sp, nac = spans(ctx), num_animated_components(ctx)
    d = ctx.doc
    if sp is None or nac is None or d.frames is None or not len(d.frames):
        return None
    if not (sp.readable & sp.flags_valid).all() or int(sp.pop.sum()) != nac or (d.frames.counts != nac).any():
        return None
    target = np.where(sp.pop > 0, np.cumsum(sp.pop) - sp.pop, 0)
    keep_static = (sp.pop == 0) & (sp.start >= 0) & ((sp.start < nac) | (nac == 0))
    target = np.where(keep_static, sp.start, target)
    rows = np.flatnonzero(target != sp.start)
    if not rows.size:
        return None
    h, data = d.hierarchy, d.source.data
    return Fix("Lay the joints' components out back to back in joint order", safe=False,
               edits=tuple(replace_token(data, h.offsets[i], h.TOKENS["start"], integer(target[i])) for i in rows))
