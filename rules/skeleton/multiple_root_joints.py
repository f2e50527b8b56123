"""More than one joint has a negative parent

What it does
------------
Reports every root joint (a joint with a negative parent) after the first one. It is a warning in
an md5mesh and an error in an md5anim.

Why it matters
--------------
The anim loader fails with `Animations may have only one root joint`, so such a mesh cannot be
animated either. The mesh loader accepts extra roots, but the animator then indexes joint -1 for
them: an out-of-bounds read (docs/engine.md §2.3, §3.2, checklist M06, A08).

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
	"head" -1 ( 0 0 2 ) ( 0 0 0 )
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

from rules._shared.skeleton import joint_label, root_indices, sentence
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD304", name="multiple-root-joints", severity="warning", targets=("md5mesh", "md5anim"),
      kind_severity={"md5anim": "error"},
      help="Give the skeleton a single root: parent every other root joint to a joint of the hierarchy")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    names, _, block = ctx.skeleton
    roots = root_indices(ctx)
    if block is None or roots.size < 2:
        return
    first = joint_label(names, roots[0])
    consequence = ("; every anim bound to this mesh will fail to load ('Animations may have only one root "
                   "joint', or the hierarchy does not match)" if ctx.kind == "md5mesh" else
                   "; the engine refuses the anim ('Animations may have only one root joint')")
    parents = block.ints("parent")
    for i in roots[1:].tolist():
        p = int(parents[i])
        yield Finding(f"{sentence(joint_label(names, i))} is another root (parent {p}); {first} is already the "
                      f"root{consequence}", start=int(block.offsets[i]), token=block.TOKENS["parent"],
                      path=block.row_path(i, "parent"))
