"""The baseframe block of an md5anim does not hold numJoints entries

What it does
------------
Compares `numJoints` with the records of the `baseframe` block. Too few entries is reported at
`numJoints`, too many at the first extra entry.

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

Fix
---
Safe, when the hierarchy holds as many joints as the baseframe: sets ``numJoints`` to that number.
When the two blocks disagree there is no fix (which one is complete is not known), as in the example
above.

For example, this file:

```md5anim
MD5Version 10
commandline ""

numFrames 1
numJoints 3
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

is fixed to:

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


@rule(code="MD208", name="baseframe-count-mismatch", severity="error", targets=("md5anim",), fix="sometimes",
      help="Give the baseframe one entry per joint")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    d = ctx.doc
    if d.baseframe is not None:
        yield from count_mismatch(d.num_joints, "numJoints", d.baseframe.offsets, "the baseframe block",
                                  ("entry", "entries"), d.baseframe.row_path, minimum=1,
                                  fixable=d.hierarchy is not None and len(d.hierarchy) == len(d.baseframe))
