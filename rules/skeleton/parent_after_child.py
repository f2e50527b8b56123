"""A joint's parent does not come before it

What it does
------------
Reports every joint after the first whose parent index is not lower than its own index (its own
index included), in the md5mesh `joints` or the md5anim `hierarchy`. Parents outside the skeleton
are left to parent-out-of-range.

Why it matters
--------------
The anim loader fails with `Invalid parent num: %d` when a parent is not earlier than its joint.
The mesh loader only rejects parents >= numJoints-1 (`Invalid parent for joint '%s'`); for other
such parents it converts the joint to parent-relative space from a parent matrix not yet computed,
so the bind pose is garbage, and the animator assumes parents come first
(docs/engine.md §2.3, §3.2, checklist M05, A07).

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 3
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
	"body" 2 ( 0 0 1 ) ( 0 0 0 )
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


@rule(code="MD302", name="parent-after-child", severity="error", targets=("md5mesh", "md5anim"),
      help="Reorder the joints so that every parent comes before its children")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    names, _, block = ctx.skeleton
    p, ok = parents(ctx)
    if block is None:
        return
    idx = np.arange(len(p))
    for i in np.flatnonzero(ok & (idx > 0) & (p >= idx) & (p < ctx.num_joints)).tolist():
        what = "is its own parent" if p[i] == i else f"has parent {joint_label(names, p[i])}, which comes after it"
        yield Finding(f"{sentence(joint_label(names, i))} {what} (a parent must come before its child)",
                      start=int(block.offsets[i]), token=block.TOKENS["parent"], path=block.row_path(i, "parent"))
