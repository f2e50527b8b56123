"""A weight's bias is not in (0, 1].

What it does
------------
Reports every ``weight`` whose bias is zero, negative or larger than 1.

Why it matters
--------------
The Doom 3 loader does not range-check biases: a vertex position is the bias-weighted sum of its
weights, so a zero weight is dead data and a negative or over-unit bias pushes the vertex away from
where its joints put it (engine-behaviour.md §2.3, §5.4, checklist M20). Doom 3 BFG asserts that
each weight lies in [0, 1] in debug builds, and assimp skips weights near zero, so the same file
skins differently across loaders (engine-behaviour.md §6.2, §7.3).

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


@rule(code="MD404", name="weight-bias-out-of-range", severity="warning", targets=("md5mesh",))
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        block = mesh.weights
        bias = block.col("bias")
        with np.errstate(invalid="ignore"):
            bad = (bias <= 0) | (bias > 1)   # NaN (unreadable) compares false
        for i in np.flatnonzero(bad):
            yield Finding(f"Weight {i} of mesh {mesh.index} has bias {float(bias[i]):.10g} "
                          f"(expected 0 < bias <= 1)",
                          start=int(block.offsets[i]), token=block.TOKENS["bias"],
                          path=block.row_path(int(i), "bias"))
