"""Two joints share a name, also when they differ only in case

What it does
------------
Reports every joint whose name was already used by an earlier joint, comparing names without
regard to ASCII case (`Hand` duplicates `hand`). Empty names are left to empty-joint-name.

Why it matters
--------------
Nothing in the loaders rejects duplicate names, but joint lookups (`GetJointHandle`) are
case-insensitive and take the first match, so channels, attachments, AFs and frame commands
silently bind to the first of the two joints (docs/engine.md §2.3, checklist M08). vkQuake
rejects duplicate anim joints (docs/engine.md §7.4).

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
	"Body" 1 ( 0 0 2 ) ( 0 0 0 )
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

from rules._shared.skeleton import joint_label, sentence
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD305", name="duplicate-joint-name", severity="warning", targets=("md5mesh", "md5anim"),
      help="Rename one of the joints so every name is unique, ignoring case")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    names, _, block = ctx.skeleton
    if block is None:
        return
    first: dict[bytes, int] = {}
    for i, name in enumerate(names):
        if not name:
            continue
        key = name.encode("utf-8", "replace").lower()   # ASCII-only, like idStr::Icmp
        j = first.setdefault(key, i)
        if j == i:
            continue
        how = "the same name as" if names[j] == name else "a name differing only in case from"
        yield Finding(f"{sentence(joint_label(names, i))} has {how} {joint_label(names, j)}; engine lookups ignore "
                      "case and take the first", start=int(block.offsets[i]), token=block.TOKENS["name"],
                      path=block.row_path(i, "name"))
