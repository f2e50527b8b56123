"""A mesh's shader is the empty string.

What it does
------------
Reports every ``mesh`` whose ``shader`` is ``""``.

Why it matters
--------------
The engine does not check the shader at load time: ``declManager->FindMaterial`` always returns
some material, so an empty name renders the mesh with the default material instead of its texture
(docs/engine.md §2.3, checklist M31). assimp invents texture names from the shader name, which
gives nothing useful for an empty one (docs/engine.md §7.3). Blender exports leave it empty
when the object had no material.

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
	shader ""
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


@rule(code="MD410", name="empty-shader", severity="info", targets=("md5mesh",),
      help="Give the mesh a material name")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        sh = mesh.shader
        if sh is not None and isinstance(sh.value, str) and sh.value.strip() == "":
            yield Finding(f"Mesh {mesh.index} has an empty shader name (the engine falls back to its "
                          f"default material)",
                          start=sh.offset, end=sh.end, path=f"meshes[{mesh.index}].shader")
