"""The bounds block of an md5anim does not hold numFrames entries

What it does
------------
Compares `numFrames` with the records of the `bounds` block. Too few entries is reported at
`numFrames`, too many at the first extra entry.

Why it matters
--------------
The anim loader reads exactly numFrames `( min ) ( max )` bounds records and then expects `}`;
too few fails with `expected '(' but found '}'` and too many at the extra `(`
(engine-behaviour.md §1.6, checklist A15). Real exporters get this wrong (52 bounds for 50 frames).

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

from rules._shared.counts import count_mismatch
from rules._shared.header import body_readable
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD209", name="bounds-count-mismatch", severity="error", targets=("md5anim",),
      help="Give the bounds block one entry per frame")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    d = ctx.doc
    if d.bounds is not None:
        yield from count_mismatch(d.num_frames, "numFrames", d.bounds.offsets, "the bounds block",
                                  ("entry", "entries"), d.bounds.row_path, minimum=1)
