"""A hierarchy joint's startIndex or component span lies outside the frame values.

What it does
------------
Reports every ``hierarchy`` joint whose first component (``startIndex``, the fourth number)
the engine rejects, or whose span ``startIndex .. startIndex + popcount(flags) - 1`` does not fit
in ``numAnimatedComponents`` values:

- when ``numAnimatedComponents`` > 0, every joint, animated or not, needs
  0 <= startIndex < numAnimatedComponents (id's exporter writes startIndex 0 for joints with
  flags 0, which passes);
- every animated joint (flags with a component bit) needs startIndex >= 0 and
  startIndex + popcount(flags) <= numAnimatedComponents.

When ``numAnimatedComponents`` is 0 (valid for Doom 3 poses) joints with flags 0 are not checked,
like in the engine.

Why it matters
--------------
``idMD5Anim::LoadAnim`` stops the load with the fatal ``Invalid first component: %d`` when
numAnimatedComponents > 0 and a joint's firstComponent is negative or not smaller than
numAnimatedComponents; it checks every joint, including joints with flags 0
(docs/engine.md §3.2, checklist A10, A14). It does not check the end of the span: a span that
runs past numAnimatedComponents reads the next frame's values, or past the array on the last
frame, and an animated joint in an anim with numAnimatedComponents 0 indexes an empty array
(docs/engine.md §3.3, checklist A11, A12). vkQuake rejects it with ``joint has bad offset``
(docs/engine.md §7.4).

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
	"body" 0 7 1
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
Unsafe, and only when the flags, ``numAnimatedComponents`` and every frame agree on how many values
there are: gives every joint the span id's and Blender's exporters write (animated joints'
components back to back in joint order, static joints startIndex 0). The file does not say which
values were meant for which joint, so a person should check the result.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.anim import bit_names, contiguous_layout_fix, joint_label, num_animated_components, spans
from rules._shared.text import plural
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD502", name="component-span-out-of-range", severity="error", targets=("md5anim",), fix="sometimes",
      help="Make the joint's startIndex and span lie inside the frame values")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    sp = spans(ctx)
    nac = num_animated_components(ctx)
    if sp is None or nac is None or nac < 0:
        return   # a negative count is header-value-out-of-range
    h = ctx.doc.hierarchy
    s, pop = sp.start, sp.pop
    first_bad = (nac > 0) & ((s < 0) | (s >= nac))                      # the engine's check
    overrun = (pop > 0) & ((s < 0) | (s + pop > nac))                   # reads past the values
    for i in np.flatnonzero(sp.readable & (first_bad | overrun)).tolist():
        si, pi, who = int(s[i]), int(pop[i]), joint_label(h.names, i).capitalize()
        if first_bad[i]:
            msg = (f"{who} has startIndex {si}, but numAnimatedComponents is {nac} "
                   f"(expected 0..{nac - 1}; the engine fails with 'Invalid first component')")
        elif nac == 0:
            msg = (f"{who} animates {plural(pi, 'component')} ({bit_names(int(sp.flags[i]))}) but "
                   f"numAnimatedComponents is 0")
        else:
            msg = (f"{who} reads components {si}..{si + pi - 1} ({bit_names(int(sp.flags[i]))}) but "
                   f"there are only {nac} (startIndex {si} + {pi} > {nac})")
        yield Finding(msg, start=int(h.offsets[i]), token=h.TOKENS["start"], path=h.row_path(i, "start"),
                      fix=contiguous_layout_fix(ctx))
