"""A triangle uses the same vert twice.

What it does
------------
Reports every ``tri`` two of whose corners are the same vert index.

Why it matters
--------------
Such a triangle has no area and draws nothing. Doom 3 does not remove degenerate triangles (the
removal is commented out in ``R_BuildDeformInfo``) and skips their degenerate edges when it builds
silhouette edges, so they only cost memory and can disturb tangents and shadow volumes
(docs/engine.md §2.3, checklist M25). They are usually an exporter or modelling artefact.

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

Fix
---
Safe when every vert stays in use: deletes the degenerate tris and renumbers the rest and
``numtris`` (a tri without area draws nothing, and the engine skips its degenerate edges). When some
verts were used only by degenerate tris, those verts and the weights only they use are deleted too,
which is unsafe: the mesh's static bounds, computed from every bind-pose vert, may shrink.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.mesh import meshes, tri_corners
from rules._shared.mesh_edit import drop_records, orphans
from rules._shared.text import plural
from rules.base import Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD407", name="degenerate-triangle", severity="info", targets=("md5mesh",), fix="sometimes",
      help="Remove the triangle (it has no area)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        c, readable = tri_corners(ctx, mesh)
        ok = readable.all(axis=1)
        a, b, d = c[:, 0], c[:, 1], c[:, 2]
        bad = ok & ((a == b) | (b == d) | (a == d))
        block = mesh.tris
        rows = np.flatnonzero(bad)
        fix = _drop(ctx.doc.source.data, mesh, rows) if rows.size else None
        for i in rows.tolist():
            row = c[i].tolist()
            pair = (0, 1) if row[0] == row[1] else (1, 2) if row[1] == row[2] else (0, 2)
            yield Finding(f"Tri {i} of mesh {mesh.index} is degenerate: corners {pair[0]} and {pair[1]} "
                          f"are both vert {row[pair[0]]} ({row[0]} {row[1]} {row[2]})",
                          start=int(block.offsets[i]), token=block.TOKENS["index"],
                          path=block.row_path(i), fix=fix)


def _drop(data: bytes, mesh, rows) -> Fix | None:
    """Delete the degenerate tris. Safe when every vert stays in use (a tri without area draws
    nothing, and the engine skips its degenerate edges); when some verts were used only by them,
    those verts and the weights only they use go too, which is unsafe: the mesh's static bounds,
    computed from every bind-pose vert, may shrink."""
    verts, weights = orphans(mesh, rows)
    edits = drop_records(data, mesh, tris=rows, verts=verts, weights=weights)
    if not edits:
        return None
    title = f"Delete the {plural(rows.size, 'degenerate tri')} of mesh {mesh.index}"
    if verts.size:
        title += f" and the {plural(verts.size, 'vert')} only they used"
    return Fix(title, safe=not verts.size, edits=tuple(edits))
