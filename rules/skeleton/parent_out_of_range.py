"""A joint's parent index is below -1 or not a joint of the skeleton

What it does
------------
Reports every joint whose parent is smaller than -1 or not smaller than `numJoints`.

Why it matters
--------------
The mesh loader fails with `Invalid parent for joint '%s'` for parents past the joint list, and
the anim loader with `Invalid parent num: %d` (docs/engine.md §2.2, §3.2). A root written as
-2 or lower passes the loaders but never matches a mesh, whose root always reports -1, and vkQuake
rejects it (docs/engine.md §3.3, §7.4, checklist M07).

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 3
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
	"body" 0 ( 0 0 1 ) ( 0 0 0 )
	"head" 5 ( 0 0 2 ) ( 0 0 0 )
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

numJoints 3
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
	"body" 0 ( 0 0 1 ) ( 0 0 0 )
	"head" 1 ( 0 0 2 ) ( 0 0 0 )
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
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.skeleton import joint_label, parents, sentence
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD303", name="parent-out-of-range", severity="error", targets=("md5mesh", "md5anim"),
      help="Set the parent to -1 (the root) or to the index of an earlier joint")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    names, _, block = ctx.skeleton
    p, ok = parents(ctx)
    n = ctx.num_joints
    if block is None:
        return
    for i in np.flatnonzero(ok & ((p < -1) | (p >= n))).tolist():
        yield Finding(f"{sentence(joint_label(names, i))} has parent {int(p[i])}, outside -1..{n - 1} "
                      f"(numJoints is {n})", start=int(block.offsets[i]), token=block.TOKENS["parent"],
                      path=block.row_path(i, "parent"))
