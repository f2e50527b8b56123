"""Two animated joints read overlapping frame values.

What it does
------------
Reports every animated ``hierarchy`` joint whose component span
``[startIndex, startIndex + popcount(flags))`` overlaps the span of an earlier-starting animated
joint, naming both joints.

Why it matters
--------------
The engine does not forbid overlapping spans (docs/engine.md §3.3), so such a file loads,
but the joints then share frame values: one joint's rotation drives another joint's translation
and the pose is wrong (docs/engine.md §5.3). id's exporter writes contiguous, disjoint spans
(docs/engine.md §9.1, checklist A13).

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 3
frameRate 24
numAnimatedComponents 6

hierarchy {
	"origin" -1 0 0
	"body" 0 7 0
	"head" 1 7 2
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
	( 1 0 1 ) ( 0 0 0 )
}

frame 0 {
	0 0 1 0 1 0
}

frame 1 {
	0 0 2 0 1 0
}
```

Use instead
-----------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 3
frameRate 24
numAnimatedComponents 6

hierarchy {
	"origin" -1 0 0
	"body" 0 7 0
	"head" 1 7 3
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
	( 1 0 1 ) ( 0 0 0 )
}

frame 0 {
	0 0 1 1 0 1
}

frame 1 {
	0 0 2 1 0 1
}
```

Fix
---
Unsafe, with the same condition and layout as component-span-out-of-range's fix: the animated
joints' components back to back in joint order. The example's frames still hold the old values, now
read by the new spans (and baseframe-not-frame-zero's fix, unsafe too, then copies frame 0 into the
baseframe).

The example, fixed:

```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 3
frameRate 24
numAnimatedComponents 6

hierarchy {
	"origin" -1 0 0
	"body" 0 7 0
	"head" 1 7 3
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
	( 0 1 0 ) ( 0 0 0 )
}

frame 0 {
	0 0 1 0 1 0
}

frame 1 {
	0 0 2 0 1 0
}
```
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.anim import contiguous_layout_fix, joint_label, spans
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD504", name="component-span-overlap", severity="warning", targets=("md5anim",), fix="sometimes",
      help="Give each animated joint its own range of frame values")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    sp = spans(ctx)
    if sp is None:
        return
    h = ctx.doc.hierarchy
    idx = np.flatnonzero(sp.readable & sp.flags_valid & (sp.pop > 0) & (sp.start >= 0))
    if idx.size < 2:
        return
    order = idx[np.lexsort((idx, sp.start[idx]))]          # by start, then joint index
    starts, ends = sp.start[order], sp.start[order] + sp.pop[order]
    run_end = np.maximum.accumulate(ends)
    # the joint reaching furthest so far (its position in `order`)
    owner = np.maximum.accumulate(np.where(ends == run_end, np.arange(order.size), 0))
    for k in np.flatnonzero(starts[1:] < run_end[:-1]).tolist():
        i, j = int(order[k + 1]), int(order[owner[k]])
        yield Finding(f"{joint_label(h.names, i).capitalize()} reads components "
                      f"{int(starts[k + 1])}..{int(ends[k + 1]) - 1}, which overlap those of "
                      f"{joint_label(h.names, j)} ({int(sp.start[j])}..{int(sp.start[j] + sp.pop[j]) - 1})",
                      start=int(h.offsets[i]), token=h.TOKENS["start"], path=h.row_path(i, "start"),
                      fix=contiguous_layout_fix(ctx))
