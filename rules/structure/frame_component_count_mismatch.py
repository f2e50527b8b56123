"""A frame does not hold numAnimatedComponents values

What it does
------------
Reports each frame (of those the engine reads) whose number of values differs from
`numAnimatedComponents`. When every frame holds the same wrong number, one diagnostic is reported at
`numAnimatedComponents` instead.

Why it matters
--------------
The anim loader reads exactly numAnimatedComponents floats per frame and then expects `}`: too
few fails with `expected float value, found '}'`, too many with `expected '}' but found ...`
(engine-behaviour.md §1.6, checklist A22).

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 1
numJoints 1
frameRate 24
numAnimatedComponents 1

hierarchy {
	"origin" -1 1 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
	0 0
}
```

Use instead
-----------
```md5anim
MD5Version 10
commandline ""

numFrames 1
numJoints 1
frameRate 24
numAnimatedComponents 1

hierarchy {
	"origin" -1 1 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
	0
}
```
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.header import body_readable, declared, engine_frames, shown
from rules._shared.text import plural
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext



@rule(code="MD212", name="frame-component-count-mismatch", severity="error", targets=("md5anim",),
      help="Give every frame exactly numAnimatedComponents values")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    d = ctx.doc
    s = d.num_animated_components
    nac = declared(s)
    if d.frames is None or nac is None or nac < 0 or not body_readable(ctx):
        return
    n = engine_frames(d)
    counts = d.frames.counts[:n]
    bad = np.flatnonzero(counts != nac)
    if not bad.size:
        return
    if n > 1 and bad.size == n and (counts == counts[0]).all():
        yield Finding(f"Every frame holds {plural(int(counts[0]), 'value')} but numAnimatedComponents is {shown(s)}",
                      start=s.offset, end=s.end, path="numAnimatedComponents")
        return
    for f in bad.tolist():
        yield Finding(f"Frame {f} holds {plural(int(counts[f]), 'value')} but numAnimatedComponents is {nac}",
                      start=int(d.frames.offsets[f]), path=f"frames[{f}]")
