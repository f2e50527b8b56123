"""A triangle corner names a vert that does not exist.

What it does
------------
Reports every ``tri`` corner that is negative or not smaller than the number of ``vert`` records
of its mesh.

Why it matters
--------------
When Doom 3 builds the mesh's deform info, ``R_RangeCheckIndexes`` stops with the fatal
``R_RangeCheckIndexes: index out of range`` (docs/engine.md §2.2, checklist M24). assimp
throws ``MD5MESH: Invalid vertex index`` (docs/engine.md §7.2), and older assimp versions
crashed on such files (docs/engine.md §7.3).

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
	tri 1 2 1 3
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
	numverts 4
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	vert 3 ( 1 1 ) 3 1
	numtris 2
	tri 0 0 1 2
	tri 1 2 1 3
	numweights 4
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
	weight 3 0 1 ( 1 1 0 )
}
```
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.mesh import known_count, meshes, tri_corners
from rules._shared.text import plural
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext

_FIELDS = ("v0", "v1", "v2")


@rule(code="MD406", name="tri-index-out-of-range", severity="error", targets=("md5mesh",),
      help="Point the triangle corner at one of the mesh's verts")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        corners, readable = tri_corners(ctx, mesh)
        nv = known_count(mesh.verts, mesh.num_verts)   # verts missing from the file: judge by numverts
        if nv is None:
            continue
        valid = f"valid 0..{nv - 1}" if nv else "the mesh has no verts"
        block = mesh.tris
        rows, cols = np.nonzero(readable & ((corners < 0) | (corners >= nv)))
        for i, c in zip(rows.tolist(), cols.tolist()):
            field = _FIELDS[c]
            yield Finding(f"Tri {i} of mesh {mesh.index}: corner {c} references vert "
                          f"{int(corners[i, c])}, but the mesh has {plural(nv, 'vert')} ({valid})",
                          start=int(block.offsets[i]), token=block.TOKENS[field],
                          path=block.row_path(i, field))
