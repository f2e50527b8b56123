"""The joints block of an md5mesh does not hold numJoints joints

What it does
------------
Compares `numJoints` with the records of the `joints` block. Too few joints is reported at
`numJoints`, too many at the first extra joint.

Why it matters
--------------
The mesh loader reads exactly numJoints joint records and then expects `}`, so any difference
stops the load with `expected ... but found ...` (docs/engine.md §1.6, checklist M03).

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 2
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}

mesh {
	shader "models/box"
	numverts 3
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	numtris 1
	tri 0 0 2 1
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```

Use instead
-----------
```md5mesh
MD5Version 10
commandline ""

numJoints 2
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
	"body" 0 ( 0 0 1 ) ( 0 0 0 )
}

mesh {
	shader "models/box"
	numverts 3
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	numtris 1
	tri 0 0 2 1
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```

Fix
---
Safe. Sets ``numJoints`` to the number of joints in the block. The engine refused the file (it reads
exactly numJoints joints and then expects ``}``); with the count fixed it reads every joint as
written. Joints are never added or removed.

The example, fixed:

```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}

mesh {
	shader "models/box"
	numverts 3
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	numtris 1
	tri 0 0 2 1
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```
"""
from __future__ import annotations

from typing import Iterator

from rules._shared.counts import count_mismatch
from rules._shared.header import body_readable
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD201", name="joint-count-mismatch", severity="error", targets=("md5mesh",), fix="sometimes",
      help="Set numJoints to the number of joints in the joints block")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    d = ctx.doc
    if d.joints is not None:
        yield from count_mismatch(d.num_joints, "numJoints", d.joints.offsets, "the joints block",
                                  ("joint", "joints"), d.joints.row_path, minimum=1,
                                  complete=d.joints.complete)
