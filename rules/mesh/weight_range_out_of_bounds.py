"""A vert's weight range starts before weight 0 or runs past the mesh's last weight.

What it does
------------
Reports every ``vert`` whose ``startWeight`` is negative, or whose ``startWeight + count`` is
larger than the number of ``weight`` records of its mesh.

Why it matters
--------------
The Doom 3 mesh loader only prints the warning ``Vertices reference out of range weights in model
(%d of %d weights).`` and then reads past the end of the weight array, and a negative
``startWeight`` is not checked at all: both read unrelated memory, which gives garbage vertex
positions or a crash (docs/engine.md §2.2, §2.3, checklist M18). assimp throws
``MD5MESH: Invalid weight index`` for the same file, and older assimp versions crashed on it
(docs/engine.md §7.2, §7.3).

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
	vert 2 ( 0 1 ) 2 2
	numtris 1
	tri 0 0 1 2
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

from rules._shared.mesh import known_count, meshes, weight_ranges
from rules._shared.text import plural
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD402", name="weight-range-out-of-bounds", severity="error", targets=("md5mesh",),
      help="Fix the vert's start weight and weight count so they name weights of this mesh")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        wr = weight_ranges(ctx, mesh)
        block = mesh.verts
        # weights missing from the file (it ends inside them, or fewer than numweights): judge the
        # ranges against numweights, so that the missing weights are reported once, not per vert
        nw = known_count(mesh.weights, mesh.num_weights)
        if nw is None:
            continue    # the file ends before the weights: nothing to judge the ranges by
        beyond = wr.readable & ((wr.start < 0) | (wr.start + np.maximum(wr.count, 0) > nw))
        for i in np.flatnonzero(beyond):
            s, n = int(wr.start[i]), int(wr.count[i])
            if s < 0:
                msg = f"Vert {i} of mesh {mesh.index} has a negative startWeight ({s} < 0)"
            elif n <= 0:
                msg = (f"Vert {i} of mesh {mesh.index} has startWeight {s} past the end of the mesh's "
                       f"{plural(nw, 'weight')} ({s} > {nw})")
            else:
                msg = (f"Vert {i} of mesh {mesh.index} uses weights {s}..{s + n - 1} but the mesh has "
                       f"{plural(nw, 'weight')} (startWeight {s} + count {n} > {nw})")
            yield Finding(msg, start=int(block.offsets[i]), token=block.TOKENS["start"],
                          path=block.row_path(int(i), "start"))
