"""A triangle uses the same vert twice.

What it does
------------
Reports every ``tri`` two of whose corners are the same vert index.

Why it matters
--------------
Such a triangle has no area and draws nothing. Doom 3 does not remove degenerate triangles (the
removal is commented out in ``R_BuildDeformInfo``) and skips their degenerate edges when it builds
silhouette edges, so they only cost memory and can disturb tangents and shadow volumes
(engine-behaviour.md §2.3, checklist M25). They are usually an exporter or modelling artefact.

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
	numtris 2
	tri 0 0 1 2
	tri 1 2 1 2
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

from rules._shared.mesh import meshes, tri_corners
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD407", name="degenerate-triangle", severity="info", targets=("md5mesh",),
      help="Remove the triangle (it has no area)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        c, readable = tri_corners(ctx, mesh)
        ok = readable.all(axis=1)
        a, b, d = c[:, 0], c[:, 1], c[:, 2]
        bad = ok & ((a == b) | (b == d) | (a == d))
        block = mesh.tris
        for i in np.flatnonzero(bad).tolist():
            row = c[i].tolist()
            pair = (0, 1) if row[0] == row[1] else (1, 2) if row[1] == row[2] else (0, 2)
            yield Finding(f"Tri {i} of mesh {mesh.index} is degenerate: corners {pair[0]} and {pair[1]} "
                          f"are both vert {row[pair[0]]} ({row[0]} {row[1]} {row[2]})",
                          start=int(block.offsets[i]), token=block.TOKENS["index"],
                          path=block.row_path(i))
