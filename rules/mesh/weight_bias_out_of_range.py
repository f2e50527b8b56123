"""A weight's bias is not in (0, 1].

What it does
------------
Reports every ``weight`` whose bias is negative or larger than 1 (a warning), or exactly zero (info).

Why it matters
--------------
The Doom 3 loader does not range-check biases: a vertex position is the bias-weighted sum of its
weights, so a negative or over-unit bias pushes the vertex away from where its joints put it
(docs/engine.md §2.3, §5.4, checklist M20). Doom 3 BFG asserts that each weight lies in [0, 1]
in debug builds (docs/engine.md §6.2). A bias of exactly 0 does no harm: it adds nothing in
Doom 3, and BFG and assimp drop the weight (docs/engine.md §5.4, §7.3); it is only waste, so
it is reported at info level, like unused-weight (exporters that keep every vertex group write
thousands of them).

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

Fix
---
Safe for a bias of exactly 0: deletes the weight and renumbers the verts' weight ranges and
``numweights`` (a zero bias adds nothing, so no vertex moves); a vert whose weights are all zero
keeps them. Unsafe for a bias above 1: clamps it to 1 (the vertex moves). A negative bias has no
fix.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.fixes import replace_token
from rules._shared.mesh import meshes, weight_ranges
from rules._shared.mesh_edit import drop_records
from rules._shared.text import plural
from rules.base import Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD404", name="weight-bias-out-of-range", severity="warning", targets=("md5mesh",), fix="sometimes",
      help="Give the weight a bias in (0, 1], or drop it")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        block = mesh.weights
        bias = block.col("bias")
        with np.errstate(invalid="ignore"):
            bad = (bias <= 0) | (bias > 1)   # NaN (unreadable) compares false
        data = ctx.doc.source.data
        drop = _drop_zeros(ctx, data, mesh, np.flatnonzero(bias == 0)) if (bias == 0).any() else None
        for i in np.flatnonzero(bad):
            b = float(bias[i])
            if b == 0:
                yield Finding(f"Weight {i} of mesh {mesh.index} has bias 0: it adds nothing to its vert (Doom 3 "
                              "BFG and assimp drop it)", start=int(block.offsets[i]), token=block.TOKENS["bias"],
                              path=block.row_path(int(i), "bias"), severity="info",
                              help="Drop the zero-bias weight (renumbering the verts' weight ranges)", fix=drop)
                continue
            # clamping moves the vertex (its bias-weighted sum changes): unsafe
            clamp = Fix(f"Clamp the bias of weight {i} to 1", safe=False,
                        edits=(replace_token(data, block.offsets[i], block.TOKENS["bias"], b"1"),)) if b > 1 else None
            yield Finding(f"Weight {i} of mesh {mesh.index} has bias {b:.10g} "
                          f"({'below 0' if b < 0 else 'above 1'}; a bias must be in (0, 1])",
                          start=int(block.offsets[i]), token=block.TOKENS["bias"],
                          path=block.row_path(int(i), "bias"), fix=clamp)


def _drop_zeros(ctx, data: bytes, mesh, zeros: np.ndarray) -> Fix | None:
    """Delete the zero-bias weights, renumbering the verts' weight ranges (safe: a zero bias adds
    nothing to its vertex, so no vertex moves). A vert whose weights are all zero keeps them: it
    would be left without any (vertex-without-weights)."""
    wr = weight_ranges(ctx, mesh)
    keep = np.zeros(len(mesh.weights), bool)
    bias = mesh.weights.col("bias")
    for v in np.flatnonzero(wr.valid).tolist():
        s, c = int(wr.start[v]), int(wr.count[v])
        if (bias[s:s + c] == 0).all():
            keep[s:s + c] = True
    zeros = zeros[~keep[zeros]]
    edits = drop_records(data, mesh, weights=zeros) if zeros.size else None
    return Fix(f"Delete the {plural(zeros.size, 'zero-bias weight')} of mesh {mesh.index}", safe=True,
               edits=tuple(edits)) if edits else None
