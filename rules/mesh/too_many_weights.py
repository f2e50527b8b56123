"""Verts with more weights than Doom 3 BFG and RBDOOM use.

What it does
------------
Reports, once per mesh, the verts that have more than ``max_weights`` weights: how many there are,
the largest count, and the first such vert.

Why it matters
--------------
Doom 3 uses every weight, but Doom 3 BFG and RBDOOM keep only the 4 largest weights of a vertex
(``MAX_VERTEX_WEIGHTS``), renormalise them and quantise them to bytes, so a vertex that depends on
more influences deforms differently there; beyond 256 weights BFG overruns a stack array
(docs/engine.md §5.4, §6.2, checklist M22). vkQuake supports up to 8 influences
(docs/engine.md §7.4).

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
	vert 0 ( 0 0 ) 0 5
	vert 1 ( 1 0 ) 5 1
	vert 2 ( 0 1 ) 6 1
	numtris 1
	tri 0 0 1 2
	numweights 7
	weight 0 0 0.2 ( 0 0 0 )
	weight 1 0 0.2 ( 0 0 0 )
	weight 2 0 0.2 ( 0 0 0 )
	weight 3 0 0.2 ( 0 0 0 )
	weight 4 0 0.2 ( 0 0 0 )
	weight 5 0 1 ( 1 0 0 )
	weight 6 0 1 ( 0 1 0 )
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
	vert 0 ( 0 0 ) 0 4
	vert 1 ( 1 0 ) 4 1
	vert 2 ( 0 1 ) 5 1
	numtris 1
	tri 0 0 1 2
	numweights 6
	weight 0 0 0.25 ( 0 0 0 )
	weight 1 0 0.25 ( 0 0 0 )
	weight 2 0 0.25 ( 0 0 0 )
	weight 3 0 0.25 ( 0 0 0 )
	weight 4 0 1 ( 1 0 0 )
	weight 5 0 1 ( 0 1 0 )
}
```

Options
-------
- ``max_weights`` (int, default 4): the most weights per vert that every target engine honours
  (Doom 3 BFG and RBDOOM use 4).
"""
from __future__ import annotations

from typing import Iterator

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rules._shared.mesh import meshes, weight_ranges
from rules._shared.text import plural
from rules.base import Finding, rule
from rules.context import LintContext


class Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    max_weights: int = Field(default=4, ge=1, description="Most weights per vert the target engines use")


@rule(code="MD409", name="too-many-weights", severity="info", targets=("md5mesh",), options=Options,
      help="Limit each vert to at most 4 weights in the exporter")
def check(ctx: LintContext, options: Options) -> Iterator[Finding]:
    for mesh in meshes(ctx):
        wr = weight_ranges(ctx, mesh)
        bad = np.flatnonzero(wr.readable & (wr.count > options.max_weights))
        if not bad.size:
            continue
        i = int(bad[0])
        most = int(wr.count[bad].max())
        block = mesh.verts
        yield Finding(f"Mesh {mesh.index} has {plural(bad.size, 'vert')} with more than {options.max_weights} weights "
                      f"(most {most}, first vert {i} with {int(wr.count[i])}); Doom 3 BFG and RBDOOM keep "
                      f"only the 4 largest",
                      start=int(block.offsets[i]), token=block.TOKENS["count"],
                      path=block.row_path(i, "count"))
