"""A joint with an empty name

What it does
------------
Reports every joint whose name is the empty string `""`.

Why it matters
--------------
The loaders accept an empty name, but a joint without a name cannot be referred to from a .def
(channels, attachments, frame commands) and is easily confused by tools that key joints by name;
joint names are never checked by the engine (docs/engine.md §2.3, checklist M08).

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
	"" 1 ( 0 0 2 ) ( 0 0 0 )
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

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD307", name="empty-joint-name", severity="info", targets=("md5mesh", "md5anim"),
      help="Give the joint a name")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    names, _, block = ctx.skeleton
    if block is None:
        return
    for i, name in enumerate(names):
        if name == "":
            yield Finding(f"Joint {i} has an empty name", start=int(block.offsets[i]),
                          token=block.TOKENS["name"], path=block.row_path(i, "name"))
