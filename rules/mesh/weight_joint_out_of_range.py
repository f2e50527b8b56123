"""A weight names a joint index that does not exist.

What it does
------------
Reports every ``weight`` whose joint index is negative or not smaller than ``numJoints``.

Why it matters
--------------
``idMD5Mesh::ParseMesh`` stops the load with the fatal ``Joint Index out of range(%d): %d``
(docs/engine.md §2.2, checklist M19). assimp throws ``MD5MESH: Invalid bone index`` and
vkQuake ``joint index out of bounds`` for the same file (docs/engine.md §7.2, §7.4).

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
	tri 0 0 1 2
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 1 1 ( 1 0 0 )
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

from rules._shared.mesh import meshes, weight_joints
from rules._shared.text import plural
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD403", name="weight-joint-out-of-range", severity="error", targets=("md5mesh",),
      help="Point the weight at one of the joints 0..numJoints-1")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    nj = ctx.num_joints
    valid = f"valid 0..{nj - 1}" if nj > 0 else "there are no joints"
    for mesh in meshes(ctx):
        joint, readable = weight_joints(ctx, mesh)
        block = mesh.weights
        for i in np.flatnonzero(readable & ((joint < 0) | (joint >= nj))):
            yield Finding(f"Weight {i} of mesh {mesh.index} references joint {int(joint[i])}, but the "
                          f"model has {plural(nj, 'joint')} ({valid})",
                          start=int(block.offsets[i]), token=block.TOKENS["joint"],
                          path=block.row_path(int(i), "joint"))
