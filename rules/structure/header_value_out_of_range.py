"""A header count outside the range the engine accepts

What it does
------------
Reports header values the loaders reject: in an md5anim `numFrames` or `numJoints` below 1 and
`numAnimatedComponents` outside 0..6·numJoints; in an md5mesh `numJoints` below 1, and a negative
`numMeshes`, `numverts`, `numtris` or `numweights`.

Why it matters
--------------
The anim loader fails with `Invalid number of frames: %d`, `Invalid number of joints: %d` and
`Invalid number of animated components: %d` (docs/engine.md §3.2, checklist A01, A02, A04).
The mesh loader fails with `Invalid size: %d` for negative mesh, triangle and weight counts and with
`Invalid size: %s` for a negative vert count; it does not check numJoints, but a negative value
crashes it and 0 fails at the first weight (docs/engine.md §2.2, §2.3, checklist M01, M02, M14).

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes -1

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
"""
from __future__ import annotations

from typing import Iterator

from rules._shared.header import body_readable, declared, shown
from schemas.blocks import Scalar
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


def _at_least(s: Scalar | None, key: str, low: int, why: str, path: str | None = None,
              where: str = "") -> Iterator[Finding]:
    n = declared(s)
    if n is not None and n < low:
        yield Finding(f"{key} is {shown(s)}{where} but must be at least {low}; {why}",
                      start=s.offset, end=s.end, path=path or key)


@rule(code="MD103", name="header-value-out-of-range", severity="error", targets=("md5mesh", "md5anim"),
      help="Set the count to the number of records in the file (within the range the engine accepts)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    d = ctx.doc
    if not body_readable(ctx):
        return
    if ctx.kind == "md5anim":
        yield from _at_least(d.num_frames, "numFrames", 1, "the engine fails with 'Invalid number of frames'")
        yield from _at_least(d.num_joints, "numJoints", 1, "the engine fails with 'Invalid number of joints'")
        nac, nj = declared(d.num_animated_components), declared(d.num_joints)
        top = 6 * nj if nj is not None and nj >= 1 else None
        if nac is not None and (nac < 0 or (top is not None and nac > top)):
            span = f"0..{top} (6 per joint, numJoints is {nj})" if top is not None else "at least 0"
            s = d.num_animated_components
            yield Finding(f"numAnimatedComponents is {shown(s)} but must be {span}; the engine fails with "
                          "'Invalid number of animated components'", start=s.offset, end=s.end,
                          path="numAnimatedComponents")
        return
    yield from _at_least(d.num_joints, "numJoints", 1,
                         "a model without joints fails at its first weight, a negative count crashes the loader")
    yield from _at_least(d.num_meshes, "numMeshes", 0, "the engine fails with 'Invalid size'")
    for mesh in d.meshes:
        for s, key in ((mesh.num_verts, "numverts"), (mesh.num_tris, "numtris"), (mesh.num_weights, "numweights")):
            yield from _at_least(s, key, 0, "the engine fails with 'Invalid size'", f"meshes[{mesh.index}].{key}",
                                 f" in mesh {mesh.index}")
