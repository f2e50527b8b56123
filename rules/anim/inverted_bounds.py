"""A frame's bounds have a minimum larger than the maximum.

What it does
------------
Reports every ``bounds`` entry (one per frame) whose min exceeds its max on an axis, naming the
frame and the axes. All-zero bounds (min == max) are not inverted.

Why it matters
--------------
The engine does not check the bounds (docs/engine.md §3.3). It uses them as the model's
render bounds for view, portal and light culling, so inverted bounds make the model pop, vanish
or lose its lighting and shadows (docs/engine.md §5.5, checklist A16). md5conv is a known
writer of such bounds (docs/engine.md §9.4).

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 3

hierarchy {
	"origin" -1 0 0
	"body" 0 7 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 3 -1 ) ( 1 1 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
}

frame 0 {
	0 0 1
}

frame 1 {
	0 0 2
}
```

Use instead
-----------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 3

hierarchy {
	"origin" -1 0 0
	"body" 0 7 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
}

frame 0 {
	0 0 1
}

frame 1 {
	0 0 2
}
```

Fix
---
Safe. Swaps the minimum and the maximum on each inverted axis, keeping both numbers as written. The
engine treated the box as empty on that axis; nothing else changes.

The example, fixed:

```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 3

hierarchy {
	"origin" -1 0 0
	"body" 0 7 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 1 -1 ) ( 1 3 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
}

frame 0 {
	0 0 1
}

frame 1 {
	0 0 2
}
```
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules.base import Edit, Finding, Fix, NoOptions, rule
from schemas.lexer import locate_token
from rules.context import LintContext

_AXES = "xyz"


@rule(code="MD505", name="inverted-bounds", severity="warning", targets=("md5anim",), fix="always",
      help="Swap the minimum and maximum on the axes where they are inverted")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    b = ctx.doc.bounds
    if b is None or not len(b):
        return
    lo, hi = b.cols("minx", "miny", "minz"), b.cols("maxx", "maxy", "maxz")
    with np.errstate(invalid="ignore"):
        bad = lo > hi                                           # NaN compares false
    for f in np.flatnonzero(bad.any(axis=1)).tolist():
        axes = np.flatnonzero(bad[f]).tolist()
        detail = ", ".join(f"{_AXES[a]}: min {lo[f, a]:.6g} > max {hi[f, a]:.6g}" for a in axes)
        field = "min" + _AXES[axes[0]]
        yield Finding(f"Bounds of frame {f} are inverted ({detail})",
                      start=int(b.offsets[f]), token=b.TOKENS[field], path=b.row_path(f, field),
                      fix=_swap(ctx.doc.source.data, b, f, axes))


def _swap(data: bytes, b, f: int, axes: list[int]) -> Fix:
    """Swap each inverted axis' minimum and maximum tokens, as written (safe: the box the engine
    culls with was empty on that axis; nothing else changes)."""
    def edits():
        out = []
        for a in axes:
            lo = locate_token(data, int(b.offsets[f]), b.TOKENS["min" + _AXES[a]])
            hi = locate_token(data, int(b.offsets[f]), b.TOKENS["max" + _AXES[a]])
            out += [Edit(lo[0], lo[1], data[hi[0]:hi[1]]), Edit(hi[0], hi[1], data[lo[0]:lo[1]])]
        return out
    return Fix(f"Swap the inverted {', '.join(_AXES[a] for a in axes)} bounds of frame {f}", safe=True, edits=edits)
