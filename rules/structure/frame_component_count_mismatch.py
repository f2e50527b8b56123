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
(docs/engine.md §1.6, checklist A22).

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

Fix
---
Safe, when every frame holds the same number of values and the hierarchy's flags animate exactly
that many: sets ``numAnimatedComponents`` to it (only the header was wrong). When frames differ from
each other there is no fix.

For example, this file:

```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 1
frameRate 24
numAnimatedComponents 1

hierarchy {
	"origin" -1 3 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
	0 0
}

frame 1 {
	0.5 0
}
```

is fixed to:

```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 1
frameRate 24
numAnimatedComponents 2

hierarchy {
	"origin" -1 3 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
	0 0
}

frame 1 {
	0.5 0
}
```
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.header import body_readable, declared, engine_frames, shown
from rules._shared.text import plural
from rules._shared.fixes import integer, replace_scalar
from rules._shared.anim import spans
from rules.base import Finding, Fix, NoOptions, rule
from rules.context import LintContext



@rule(code="MD212", name="frame-component-count-mismatch", severity="error", targets=("md5anim",), fix="sometimes",
      help="Give every frame exactly numAnimatedComponents values")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    d = ctx.doc
    s = d.num_animated_components
    nac = declared(s)
    if d.frames is None or nac is None or nac < 0 or not body_readable(ctx):
        return
    n = engine_frames(d)
    if not d.frames.complete and n == len(d.frames):
        n -= 1          # the file ends inside the last frame: unexpected-eof says so
    counts = d.frames.counts[:n]
    bad = np.flatnonzero(counts != nac)
    if not bad.size:
        return
    if n > 1 and bad.size == n and (counts == counts[0]).all():
        held = int(counts[0])
        sp = spans(ctx)
        fix = None
        if sp is not None and (sp.readable & sp.flags_valid).all() and int(sp.pop.sum()) == held:
            # the frames and the flags agree on the layout: only the header is wrong
            fix = Fix(f"Set numAnimatedComponents to {held}", safe=True, edits=(replace_scalar(s, integer(held)),))
        yield Finding(f"Every frame holds {plural(held, 'value')} but numAnimatedComponents is {shown(s)}",
                      start=s.offset, end=s.end, path="numAnimatedComponents", fix=fix)
        return
    for f in bad.tolist():
        yield Finding(f"Frame {f} holds {plural(int(counts[f]), 'value')} but numAnimatedComponents is {nac}",
                      start=int(d.frames.offsets[f]), path=f"frames[{f}]")
