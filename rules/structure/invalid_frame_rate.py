"""An md5anim frameRate of 0 or less

What it does
------------
Reports an md5anim whose `frameRate` is 0 or negative (after the engine's truncation to an
integer, so `0.5` counts as 0).

Why it matters
--------------
The anim loader rejects a negative rate with `Invalid frame rate: %d`, but lets 0 through and
then computes the anim length as an integer division by the frame rate, which crashes the engine
(docs/engine.md §3.2, §3.3, checklist A03).

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 1
numJoints 1
frameRate 0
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

from rules._shared.header import body_readable, declared, shown
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD104", name="invalid-frame-rate", severity="error", targets=("md5anim",),
      help="Set frameRate to a positive integer (24 is the usual value)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    s = ctx.doc.frame_rate
    n = declared(s)
    if n is None or n > 0 or not body_readable(ctx):
        return
    why = ("the engine divides the anim length by it and crashes" if n == 0
           else "the engine fails with 'Invalid frame rate'")
    yield Finding(f"frameRate is {shown(s)} but must be at least 1; {why}", start=s.offset, end=s.end,
                  path="frameRate")
