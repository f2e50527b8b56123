"""A mesh declares no verts or no triangles.

What it does
------------
Reports every ``mesh`` block whose ``numverts`` or ``numtris`` is 0.

Why it matters
--------------
Doom 3 loads an empty mesh but draws nothing for it. assimp skips empty meshes ("MD5 files
exported from Blender can have empty meshes") and libprimis prints ``empty mesh in %s``, so the
mesh count differs between loaders (docs/engine.md §7.3, §7.4, checklist M27). Keless-lineage
Blender exporters write an empty mesh for every submesh without weights (docs/engine.md §9.3),
which usually means geometry was lost at export.

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 2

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

mesh {
	shader "models/lid"
	numverts 0
	numtris 0
	numweights 0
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

from rules._shared.mesh import meshes
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD408", name="empty-mesh", severity="info", targets=("md5mesh",),
      help="Remove the empty mesh, or export its geometry")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        nv = mesh.num_verts.int_value if mesh.num_verts is not None else None
        nt = mesh.num_tris.int_value if mesh.num_tris is not None else None
        empty = [f"{n} {what}" for n, what in ((nv, "verts"), (nt, "tris")) if n == 0]
        if empty and not (len(mesh.verts) and len(mesh.tris)):
            yield Finding(f"Mesh {mesh.index} is empty ({' and '.join(empty)}); it draws nothing "
                          f"and assimp and libprimis drop it",
                          start=mesh.offset, end=mesh.offset + 4, path=f"meshes[{mesh.index}]")
