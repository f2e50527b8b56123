"""Verts that no triangle uses.

What it does
------------
Reports, once per mesh, the ``vert`` records that no ``tri`` references: how many there are and
the first one.

Why it matters
--------------
An unreferenced vertex is skinned every frame but never drawn. Doom 3 does not report it (the
message in ``R_BuildDeformInfo`` is commented out), so it only costs time and memory
(docs/engine.md §2.3, checklist M26). Many unused verts usually mean an exporter kept geometry
that was deleted or hidden.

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
	numverts 4
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	vert 3 ( 1 1 ) 3 1
	numtris 1
	tri 0 0 1 2
	numweights 4
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
	weight 3 0 1 ( 1 1 0 )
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

Fix
---
Unsafe. Deletes the verts no triangle uses, the weights only they use, and renumbers verts, tri
corners, weight ranges and counts. No triangle draws them, but the engine's static bounds (used when
no anim plays) are computed from every bind-pose vert and may shrink.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.mesh import meshes, missing, tri_corners
from rules._shared.text import plural
from rules._shared.mesh_edit import drop_records, unused_weights_after
from rules.base import Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD412", name="unused-vertex", severity="info", targets=("md5mesh",), fix="sometimes",
      help="Remove the unused verts, or use them in a triangle")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        if missing(mesh.tris, mesh.num_tris):
            continue    # tris are missing: their verts look unused only because of that
        nv = len(mesh.verts)
        if not nv or not len(mesh.tris):
            continue   # an empty mesh is empty-mesh's business
        corners, readable = tri_corners(ctx, mesh)
        c = corners[readable & (corners >= 0) & (corners < nv)]
        unused = np.flatnonzero(np.bincount(c, minlength=nv)[:nv] == 0)
        if not unused.size:
            continue
        i = int(unused[0])
        block = mesh.verts
        weights = unused_weights_after(mesh, unused)
        edits = drop_records(ctx.doc.source.data, mesh, verts=unused, weights=weights)
        # unsafe: no triangle draws them, but the engine's static bounds (no anim playing) are computed
        # from every bind-pose vert, so they may shrink
        fix = Fix(f"Delete the {plural(unused.size, 'unused vert')} of mesh {mesh.index} (and the weights only they use)",
                  safe=False, edits=tuple(edits)) if edits else None
        yield Finding(f"Mesh {mesh.index} has {unused.size} of {plural(nv, 'vert')} that no triangle uses "
                      f"(first: vert {i})",
                      start=int(block.offsets[i]), token=block.TOKENS["index"], path=block.row_path(i), fix=fix)
