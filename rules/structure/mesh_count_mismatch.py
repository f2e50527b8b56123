"""An md5mesh does not hold numMeshes mesh blocks

What it does
------------
Compares `numMeshes` with the `mesh` blocks of the file. Fewer blocks is an error, reported at
`numMeshes`; more is a warning, reported at the first extra mesh.

Why it matters
--------------
The loader reads exactly numMeshes mesh blocks: a missing one fails with
`couldn't find expected 'mesh'`, while blocks after the last expected one are never read, so the
extra meshes silently do not exist in the game (docs/engine.md §1.6, checklist M12).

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
	tri 0 0 2 1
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
	tri 0 0 2 1
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```

Fix
---
Safe when mesh blocks are missing (the engine refused the file); unsafe when there are extra mesh
blocks: the engine ignores those today, and raising ``numMeshes`` makes it draw them. Sets
``numMeshes`` to the mesh blocks in the file.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.counts import count_mismatch
from rules._shared.header import body_readable
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD202", name="mesh-count-mismatch", severity="error", targets=("md5mesh",), fix="sometimes",
      help="Set numMeshes to the number of mesh blocks")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    d = ctx.doc
    offsets = np.array([m.offset for m in d.meshes], dtype=np.int64)
    last = d.meshes[-1] if d.meshes else None
    complete = last is None or all(b.complete for b in (last.verts, last.tris, last.weights))
    yield from count_mismatch(d.num_meshes, "numMeshes", offsets, "the file", ("mesh", "meshes"),
                              lambda i: f"meshes[{i}]", extra_severity="warning",
                              extra_note="; the engine ignores the extra meshes", complete=complete)
