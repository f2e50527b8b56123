"""The anim has a different number of joints than the mesh it is bound to.

What it does
------------
Compares the anim's ``numJoints`` with the mesh's (each as the engine reads it: the declared count).

Why it matters
--------------
When a modelDef binds an anim to a mesh, ``idMD5Anim::CheckModelHierarchy`` refuses it with
``Model '%s' has different # of joints than anim '%s'``: a drop error in Doom 3, dhewm3 and Quake 4
(BFG only warns and then reads past the model's joints) (docs/engine.md §6.1, checklist X01).

Example
-------
```text
mesh: numJoints 56 (trapper.md5mesh)
anim: numJoints 24 (trapper_pain.md5anim, exported from an older 24-joint rig)
```

Use instead
-----------
```text
mesh: numJoints 56
anim: numJoints 56, exported from the same rig as the mesh
```
"""
from __future__ import annotations

from typing import Iterator

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext
from rules.pair import counts, mesh_name, readable


@rule(code="MD601", name="anim-joint-count-mismatch", severity="error", targets=("pair",),
      help="Export the anim from the same skeleton as the mesh")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if ctx.mesh is None or not (readable(ctx.doc) and readable(ctx.mesh)):
        return
    c = counts(ctx)
    if c is None or c[0] == c[1]:
        return
    s = ctx.doc.num_joints
    start, end = (s.offset, s.end) if s is not None else (0, None)
    yield Finding(f"The anim has {c[0]} joints but {mesh_name(ctx)} has {c[1]}: the engine refuses to bind "
                  f"it ('Model has different # of joints than anim')", start=start, end=end, path="numJoints")
