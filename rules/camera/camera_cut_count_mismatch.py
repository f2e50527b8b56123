"""The cuts block holds a different number of cuts than numCuts.

What it does
------------
Counts the integers of the ``cuts`` block and compares them with numCuts (when numCuts is valid and
the block is closed).

Why it matters
--------------
The loader reads exactly numCuts integers and then expects ``}``; any other count is a drop error
(``expected '}' but found ...`` or ``expected integer ... found '}'``; docs/engine.md §1.6 and
§4.1).

Example
-------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 4
frameRate 24
numCuts 2

cuts {
	2
}

camera {
	( 0 0 64 ) ( 0 0 0 ) 90
	( 8 0 64 ) ( 0 0 0.0871557427 ) 90
	( 16 0 64 ) ( 0 0 0.1736481777 ) 90
	( -128 32 80 ) ( 0 0 0.7071067691 ) 75
}
```

Use instead
-----------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 4
frameRate 24
numCuts 1

cuts {
	2
}

camera {
	( 0 0 64 ) ( 0 0 0 ) 90
	( 8 0 64 ) ( 0 0 0.0871557427 ) 90
	( 16 0 64 ) ( 0 0 0.1736481777 ) 90
	( -128 32 80 ) ( 0 0 0.7071067691 ) 75
}
```
"""
from __future__ import annotations

from typing import Iterator


from rules.base import Finding, NoOptions, rule
from rules.camera import valid_cuts
from rules.context import LintContext


@rule(code="MD707", name="camera-cut-count-mismatch", severity="error", targets=("md5camera",),
      help="Set numCuts to the number of cuts in the cuts block")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    n = valid_cuts(ctx.doc)
    if n is None or ctx.doc.cuts_end is None or len(ctx.doc.cuts) == n:
        return
    got = len(ctx.doc.cuts)
    if got > n:
        c = ctx.doc.cuts[n]
        yield Finding(f"The cuts block has {got} cuts but numCuts is {n}: the engine expects '}}' here and fails",
                      start=c.offset, end=c.end, path=f"cuts[{n}]")
    else:
        s = ctx.doc.num_cuts
        yield Finding(f"The cuts block has {got} cuts but numCuts is {n}: the engine fails at the block's '}}'",
                      start=s.offset, end=s.end, path="numCuts")
