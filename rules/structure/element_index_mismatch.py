"""The number after vert, tri or weight is not the record's position

What it does
------------
Reports, once per block, the first `vert`, `tri` or `weight` record whose index number differs
from its position in the mesh (0, 1, 2 ...), with the number of misnumbered records in the block.

Why it matters
--------------
Doom 3 reads the number and throws it away, using records in file order, but assimp, vkQuake
and libprimis store each record at the index it names (docs/engine.md §2.1, §7.1, checklist
M16). A misnumbered file therefore shows different geometry in those loaders.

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
	vert 2 ( 1 0 ) 1 1
	vert 1 ( 0 1 ) 2 1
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
Safe. Renumbers the records 0, 1, 2 ... in file order. The engine ignores these numbers, so it reads
the file exactly as before; assimp, vkQuake and Cube 2, which index by them, now agree with it.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.header import body_readable
from rules._shared.fixes import integer, replace_token
from rules.base import Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD206", name="element-index-mismatch", severity="info", targets=("md5mesh",), fix="always",
      help="Renumber the records 0, 1, 2 ... in file order (other loaders index by this number)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    for mesh in ctx.doc.meshes:
        for block in (mesh.verts, mesh.tris, mesh.weights):
            if not len(block):
                continue
            raw, idx = block.col("index"), block.ints("index")
            bad = np.flatnonzero(np.isfinite(raw) & (idx != np.arange(len(block))))
            if not bad.size:
                continue
            i = int(bad[0])
            more = f"; {bad.size} of {len(block)} {block.LAYOUT.keyword}s in this mesh are misnumbered" if bad.size > 1 else ""
            yield Finding(f"{block.LAYOUT.keyword.capitalize()} {i} of mesh {mesh.index} is numbered {int(idx[i])} "
                          f"(expected {i}){more}", start=int(block.offsets[i]), token=block.TOKENS["index"],
                          path=block.row_path(i, "index"), fix=_renumber(ctx.doc.source.data, block, bad))


def _renumber(data: bytes, block, rows) -> Fix:
    """Number the records 0, 1, 2 ... (safe: the engine ignores these numbers)."""
    kw = block.LAYOUT.keyword
    return Fix(f"Renumber the {kw}s of {block.path.split('.')[0]} 0, 1, 2 ...", safe=True,
               edits=lambda: [replace_token(data, block.offsets[i], block.TOKENS["index"], integer(i)) for i in rows])
