"""A vert's weight biases do not sum to 1.

What it does
------------
Adds up the biases of each vert's weights and reports every vert whose sum differs from 1 by more
than ``tolerance``. Verts whose weight range is empty or out of bounds are left to
vertex-without-weights and weight-range-out-of-bounds.

Why it matters
--------------
Doom 3 does not normalise the weights: the skinned position is the bias-weighted sum of the
weights' joint-space offsets, so a vertex whose biases sum to less or more than 1 is pulled toward
or pushed away from the model origin (docs/engine.md §2.3, §5.4, checklist M21). Doom 3 BFG
and RBDOOM renormalise the four largest weights instead, and assert in debug builds that the sum
lies in (0.999, 1.001), so the same file looks different there (docs/engine.md §5.4, §6.2);
exporters that round weights drift by up to about 1e-3 (docs/engine.md §9.4).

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
	weight 0 0 0.5 ( 0 0 0 )
	weight 1 1 0.25 ( 0 0 -1 )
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
	vert 0 ( 0 0 ) 0 2
	vert 1 ( 1 0 ) 2 1
	vert 2 ( 0 1 ) 3 1
	numtris 1
	tri 0 0 1 2
	numweights 4
	weight 0 0 0.75 ( 0 0 0 )
	weight 1 1 0.25 ( 0 0 -1 )
	weight 2 0 1 ( 1 0 0 )
	weight 3 0 1 ( 0 1 0 )
}
```

Fix
---
Unsafe. Divides each weight's bias by the vert's sum so that they sum to exactly 1 as written (the
largest absorbs the rounding), in the file's number style. The vertex moves to where its joints put
it, which is what the exporter meant, but not where the engine drew it. Verts with a zero sum or a
non-positive bias have no fix.

The example, fixed:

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
	weight 0 0 0.6667 ( 0 0 0 )
	weight 1 1 0.3333 ( 0 0 -1 )
	weight 2 0 1 ( 1 0 0 )
	weight 3 0 1 ( 0 1 0 )
}
```

Options
-------
- ``tolerance`` (float, default 0.001): the largest accepted difference between a vert's bias sum
  and 1 (Doom 3 BFG's debug assert uses 0.001).
"""
from __future__ import annotations

from typing import Iterator

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rules._shared.mesh import bias_sums, meshes, missing, weight_ranges
from rules._shared.tolerance import beyond
from rules._shared.fixes import NumberStyle, normalised_biases, replace_token
from rules.base import Finding, Fix, rule
from rules.context import LintContext


class Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    tolerance: float = Field(default=1e-3, ge=0,
                             description="Largest accepted |sum of a vert's biases - 1|")


@rule(code="MD405", name="weight-sum-not-one", severity="warning", targets=("md5mesh",), fix="sometimes",
      options=Options,
      help="Renormalise the vert's weights so their biases sum to 1")
def check(ctx: LintContext, options: Options) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        if missing(mesh.weights, mesh.num_weights):
            continue    # the verts' ranges no longer line up with the weights: the count rule says why
        sums = bias_sums(ctx, mesh)
        with np.errstate(invalid="ignore"):
            bad = beyond(np.abs(sums - 1.0), options.tolerance)   # NaN (invalid range) compares false
        if not bad.any():
            continue
        wr = weight_ranges(ctx, mesh)
        block = mesh.verts
        data = ctx.doc.source.data
        style = NumberStyle.of(data, int(mesh.weights.offsets[0]) if len(mesh.weights) else 0).at_least(4)
        for i in np.flatnonzero(bad):
            s, n = int(wr.start[i]), int(wr.count[i])
            yield Finding(f"Vert {i} of mesh {mesh.index}: the biases of weights {s}..{s + n - 1} sum "
                          f"to {float(sums[i]):.6g} (expected 1 ± {options.tolerance:g})",
                          start=int(block.offsets[i]), token=block.TOKENS["count"],
                          path=block.row_path(int(i)), fix=_renormalise(data, style, mesh.weights, s, n, i))


def _renormalise(data: bytes, style, w, s: int, n: int, vert: int) -> Fix | None:
    """Divide the vert's biases by their sum (unsafe: the vertex moves to where its joints put it,
    which is the intent, but not where the engine drew it)."""
    new = normalised_biases(style, w.col("bias")[s:s + n])
    if new is None:
        return None
    return Fix(f"Renormalise the biases of vert {vert} to sum to 1", safe=False,
               edits=tuple(replace_token(data, w.offsets[k], w.TOKENS["bias"], t) for k, t in zip(range(s, s + n), new)))
