"""Joint 0 is not the root of the skeleton

What it does
------------
Reports a skeleton whose first joint (in the md5mesh `joints` or the md5anim `hierarchy`) has a
parent index of 0 or more instead of -1. (A first joint with a parent below -1 is a root, but an
invalid one: parent-out-of-range reports it.)

Why it matters
--------------
The anim loader fails with `Invalid parent num: %d` unless joint 0 has a negative parent, and the
animator assumes joint 0 is the root ("first joint is always root"); a mesh whose joint 0 is not
the root cannot be bound to any anim (docs/engine.md §2.3, §3.2, checklist M04, A06).

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 3
numMeshes 1

joints {
	"origin" 1 ( 0 0 0 ) ( 0 0 0 )
	"body" -1 ( 0 0 1 ) ( 0 0 0 )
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

from rules._shared.skeleton import joint_label, parents, sentence
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD301", name="root-not-first", severity="error", targets=("md5mesh", "md5anim"),
      help="Make joint 0 the root (parent -1) and re-export the skeleton root first")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    names, _, block = ctx.skeleton
    p, ok = parents(ctx)
    if block is None or not len(block) or not ok[0] or p[0] < 0:
        return
    par = f" ({joint_label(names, p[0])})" if p[0] < len(names) else ""
    yield Finding(f"{sentence(joint_label(names, 0))} has parent {int(p[0])}{par} but the first joint must be "
                  "the root (parent -1)", start=int(block.offsets[0]), token=block.TOKENS["parent"],
                  path=block.row_path(0, "parent"))
