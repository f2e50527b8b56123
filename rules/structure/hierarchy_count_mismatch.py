"""The hierarchy block of an md5anim does not hold numJoints joints

What it does
------------
Compares `numJoints` with the records of the `hierarchy` block. Too few joints is reported at
`numJoints`, too many at the first extra joint.

Why it matters
--------------
The anim loader reads exactly numJoints hierarchy records and then expects `}`, so any difference
stops the load (engine-behaviour.md §1.6, checklist A05).

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 1
numJoints 2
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
	( 0 0 1 ) ( 0 0 0 )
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
numJoints 2
frameRate 24
numAnimatedComponents 1

hierarchy {
	"origin" -1 1 0
	"body" 0 0 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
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


@rule(code="MD207", name="hierarchy-count-mismatch", severity="error", targets=("md5anim",),
      help="Set numJoints to the number of joints in the hierarchy block")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    d = ctx.doc
    if d.hierarchy is not None:
        yield from count_mismatch(d.num_joints, "numJoints", d.hierarchy.offsets, "the hierarchy block",
                                  ("joint", "joints"), d.hierarchy.row_path, minimum=1)
