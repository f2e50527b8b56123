"""A vert has no joint weights (weight count 0 or negative).

What it does
------------
Reports every ``vert`` whose weight count (the last number of the record) is 0, which the engine
refuses, or negative, which it accepts and then mis-reads.

Why it matters
--------------
``idMD5Mesh::ParseMesh`` stops the load with the fatal ``Vertex without any joint weights.`` when
a vert's weight count is 0 (docs/engine.md §2.2, checklist M17). A negative count passes that
test (it only checks ``== 0``) but breaks the weight-index bookkeeping of the whole mesh, so the
following verts are skinned with the wrong weights (docs/engine.md §2.3). Keless-lineage
Blender exporters write such verts when a vertex has no bone influence (docs/engine.md §9.3).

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
	vert 2 ( 0 1 ) 1 0
	numtris 1
	tri 0 0 1 2
	numweights 2
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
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
	tri 0 0 1 2
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.mesh import meshes, weight_ranges
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD401", name="vertex-without-weights", severity="error", targets=("md5mesh",),
      help="Weight the vert to at least one joint")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        wr = weight_ranges(ctx, mesh)
        block = mesh.verts
        for i in np.flatnonzero(wr.readable & (wr.count <= 0)):
            n = int(wr.count[i])
            what = "no weights (weight count 0)" if n == 0 else f"a negative weight count ({n} < 1)"
            yield Finding(f"Vert {i} of mesh {mesh.index} has {what}",
                          start=int(block.offsets[i]), token=block.TOKENS["count"],
                          path=block.row_path(int(i), "count"))
