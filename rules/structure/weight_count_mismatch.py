"""A mesh does not hold numweights weight records

What it does
------------
Compares each mesh's `numweights` with its `weight` records. Too few records is reported at
`numweights`, too many at the first extra `weight`.

Why it matters
--------------
The mesh loader reads exactly numweights `weight` records and then expects the next keyword, so a
difference stops the load, for example with `expected 'weight' but found ...` or
`expected '}' but found 'weight'`
(docs/engine.md §1.6, checklist M15).

Example
-------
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
	numweights 2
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

Fix
---
Safe. Sets ``numweights`` to the weight records of the mesh. The engine refused the file; with the
count fixed it reads every weight as written.
"""
from __future__ import annotations

from typing import Iterator

from rules._shared.counts import count_mismatch
from rules._shared.header import body_readable
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD205", name="weight-count-mismatch", severity="error", targets=("md5mesh",), fix="sometimes",
      help="Set numweights to the number of weight records of the mesh")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    for mesh in ctx.doc.meshes:
        block = mesh.weights
        yield from count_mismatch(mesh.num_weights, f"meshes[{mesh.index}].numweights", block.offsets,
                                  f"mesh {mesh.index}", ("weight", "weights"), block.row_path,
                                  complete=block.complete)
