"""A weight's bias is not in (0, 1].

What it does
------------
Reports every ``weight`` whose bias is negative or larger than 1 (a warning), or exactly zero (info).

Why it matters
--------------
The Doom 3 loader does not range-check biases: a vertex position is the bias-weighted sum of its
weights, so a negative or over-unit bias pushes the vertex away from where its joints put it
(engine-behaviour.md §2.3, §5.4, checklist M20). Doom 3 BFG asserts that each weight lies in [0, 1]
in debug builds (engine-behaviour.md §6.2). A bias of exactly 0 does no harm: it adds nothing in
Doom 3, and BFG and assimp drop the weight (engine-behaviour.md §5.4, §7.3); it is only waste, so
it is reported at info level, like unused-weight (exporters that keep every vertex group write
thousands of them).

Example
-------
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
	vert 0 ( 0 0 ) 0 2
	vert 1 ( 1 0 ) 2 1
	vert 2 ( 0 1 ) 3 1
	numtris 1
	tri 0 0 1 2
	numweights 4
	weight 0 0 1 ( 0 0 0 )
	weight 1 1 0 ( 0 0 -1 )
	weight 2 0 1 ( 1 0 0 )
	weight 3 0 1 ( 0 1 0 )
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

from rules._shared.mesh import meshes
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD404", name="weight-bias-out-of-range", severity="warning", targets=("md5mesh",),
      help="Give the weight a bias in (0, 1], or drop it")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        block = mesh.weights
        bias = block.col("bias")
        with np.errstate(invalid="ignore"):
            bad = (bias <= 0) | (bias > 1)   # NaN (unreadable) compares false
        for i in np.flatnonzero(bad):
            b = float(bias[i])
            if b == 0:
                yield Finding(f"Weight {i} of mesh {mesh.index} has bias 0: it adds nothing to its vert (Doom 3 "
                              "BFG and assimp drop it)", start=int(block.offsets[i]), token=block.TOKENS["bias"],
                              path=block.row_path(int(i), "bias"), severity="info",
                              help="Drop the zero-bias weight (renumbering the verts' weight ranges)")
                continue
            yield Finding(f"Weight {i} of mesh {mesh.index} has bias {b:.10g} "
                          f"({'below 0' if b < 0 else 'above 1'}; a bias must be in (0, 1])",
                          start=int(block.offsets[i]), token=block.TOKENS["bias"],
                          path=block.row_path(int(i), "bias"))
