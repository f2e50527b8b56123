"""Weights that no vert uses.

What it does
------------
Reports, once per mesh, the ``weight`` records that lie outside every vert's weight range: how
many there are and the first one.

Why it matters
--------------
The engine reads weights only through the verts' ranges, so an unreferenced weight is dead data.
It is harmless to Doom 3 (docs/engine.md §2.3) but usually means an exporter dropped or
re-indexed verts (checklist M26).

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
	vert 2 ( 0 1 ) 3 1
	numtris 1
	tri 0 0 1 2
	numweights 4
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 5 5 5 )
	weight 3 0 1 ( 0 1 0 )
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
Safe. Deletes the weights no vert uses and renumbers the verts' weight ranges, the weight records
and ``numweights``. No vertex reads them, so nothing the engine draws changes.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.mesh import meshes, missing, weight_ranges
from rules._shared.text import plural
from rules._shared.mesh_edit import drop_records
from rules.base import Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD411", name="unused-weight", severity="info", targets=("md5mesh",), fix="sometimes",
      help="Remove the unused weights (renumbering the verts' weight ranges)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        if missing(mesh.verts, mesh.num_verts):
            continue    # verts are missing: their weights look unused only because of that
        wr = weight_ranges(ctx, mesh)
        nw = wr.num_weights
        if not nw or not len(wr.start):
            continue
        # coverage by a difference array over the used ranges, clipped to the records present
        # (an out-of-bounds range still reads the weights it overlaps)
        used = wr.readable & (wr.count >= 1)
        lo = np.clip(wr.start[used], 0, nw)
        hi = np.clip(wr.start[used] + wr.count[used], 0, nw)
        keep = hi > lo
        diff = np.bincount(lo[keep], minlength=nw + 1) - np.bincount(hi[keep], minlength=nw + 1)
        unused = np.flatnonzero(np.cumsum(diff[:nw]) == 0)
        if not unused.size:
            continue
        i = int(unused[0])
        block = mesh.weights
        data = ctx.doc.source.data
        edits = drop_records(data, mesh, weights=unused)
        # safe: no vert reads these weights, so no vertex moves
        fix = Fix(f"Delete the {plural(unused.size, 'unused weight')} of mesh {mesh.index}", safe=True,
                  edits=tuple(edits)) if edits else None
        yield Finding(f"Mesh {mesh.index} has {unused.size} of {plural(nw, 'weight')} that no vert uses "
                      f"(first: weight {i})",
                      start=int(block.offsets[i]), token=block.TOKENS["index"], path=block.row_path(i), fix=fix)
