"""The baseframe block of an md5anim does not hold numJoints entries

What it does
------------
Compares `numJoints` with the records of the `baseframe` block. Too few entries is reported at
`numJoints`, too many at the first extra entry. When the hierarchy holds as many joints as the
baseframe, only `numJoints` is wrong: hierarchy-count-mismatch reports that once (and fixes it).

Why it matters
--------------
The anim loader reads exactly numJoints `( x y z ) ( qx qy qz )` baseframe records and then
expects `}`, so any difference stops the load (docs/engine.md §1.6, checklist A19).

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
	"body" 0 0 0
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


@rule(code="MD208", name="baseframe-count-mismatch", severity="error", targets=("md5anim",),
      help="Give the baseframe one entry per joint")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    d = ctx.doc
    if d.baseframe is None:
        return
    if d.hierarchy is not None and len(d.hierarchy) == len(d.baseframe) and d.hierarchy.complete:
        return          # the hierarchy agrees with the baseframe: numJoints is wrong (hierarchy-count-mismatch)
    yield from count_mismatch(d.num_joints, "numJoints", d.baseframe.offsets, "the baseframe block",
                              ("entry", "entries"), d.baseframe.row_path, minimum=1, fixable=False,
                              complete=d.baseframe.complete)
