"""A joint of the anim has a different name than the mesh joint at the same index.

What it does
------------
With equal joint counts, compares the anim's hierarchy names with the mesh's joint names index by
index, exactly and case-sensitively, and names both names and the index. When more than a few
joints differ (a different skeleton), one diagnostic sums them up.

Why it matters
--------------
``CheckModelHierarchy`` compares the names in order, case-sensitively, and refuses the anim with
``Model '%s''s joint names don't match anim '%s''s`` (a drop error; docs/engine.md §6.1,
checklist X02). Same names in another order are a mismatch too.

Example
-------
```text
mesh joints:     "origin" "Body" "Lupperarm" ...
anim hierarchy:  "origin" "Body" "LUpperArm" ...   (joint 2 renamed)
```

Use instead
-----------
```text
mesh joints:     "origin" "Body" "Lupperarm" ...
anim hierarchy:  "origin" "Body" "Lupperarm" ...
```
"""
from __future__ import annotations

from typing import Iterator

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext
from rules.pair import MAX_JOINT_FINDINGS, joint_lists, mesh_name


@rule(code="MD602", name="anim-joint-name-mismatch", severity="error", targets=("pair",),
      help="Export the anim from the same skeleton as the mesh (joint names must match exactly, in order)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if ctx.mesh is None:
        return
    got = joint_lists(ctx)
    if got is None:
        return
    anames, _, h, mnames, _ = got
    bad = [i for i, (a, m) in enumerate(zip(anames, mnames)) if a != m]
    if not bad:
        return
    mesh = mesh_name(ctx)

    def detail(i):
        a, m = anames[i], mnames[i]
        case = " (they differ only in case; the engine compares case-sensitively)" if a.lower() == m.lower() else ""
        return f"joint {i} is {a!r} in the anim but {m!r} in {mesh}{case}"

    if len(bad) <= MAX_JOINT_FINDINGS:
        for i in bad:
            yield Finding(f"Joint names do not match: {detail(i)}", start=int(h.offsets[i]), token=0,
                          path=h.row_path(i, "name"))
        return
    i = bad[0]
    moved = sum(1 for k in bad if anames[k] in set(mnames))
    extra = f"; {moved} of them exist in the mesh at another index" if moved else ""
    yield Finding(f"Joint names do not match at {len(bad)} of {len(anames)} joints (first: {detail(i)}){extra}",
                  start=int(h.offsets[i]), token=0, path=h.row_path(i, "name"))
