"""The hierarchy block of an md5anim does not hold numJoints joints

What it does
------------
Compares `numJoints` with the records of the `hierarchy` block. Too few joints is reported at
`numJoints`, too many at the first extra joint.

Why it matters
--------------
The anim loader reads exactly numJoints hierarchy records and then expects `}`, so any difference
stops the load (docs/engine.md §1.6, checklist A05).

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

Fix
---
Safe, when the baseframe holds as many entries as the hierarchy: sets ``numJoints`` to that number
(the engine refused the file; now it reads both blocks as written). When the two blocks disagree
there is no fix: which one is complete is not known.

For example, this file:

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


@rule(code="MD207", name="hierarchy-count-mismatch", severity="error", targets=("md5anim",), fix="sometimes",
      help="Set numJoints to the number of joints in the hierarchy block")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    d = ctx.doc
    if d.hierarchy is not None:
        yield from count_mismatch(d.num_joints, "numJoints", d.hierarchy.offsets, "the hierarchy block",
                                  ("joint", "joints"), d.hierarchy.row_path, minimum=1,
                                  fixable=d.baseframe is None or len(d.baseframe) == len(d.hierarchy),
                                  complete=d.hierarchy.complete)
