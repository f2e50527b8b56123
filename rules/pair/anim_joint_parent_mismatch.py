"""A joint of the anim has a different parent than the mesh joint at the same index.

What it does
------------
With equal joint counts, compares the anim's hierarchy parent indices with the mesh's joint
parents (the mesh root counts as -1) index by index. When more than a few joints differ, one
diagnostic sums them up.

Why it matters
--------------
``CheckModelHierarchy`` refuses the anim with ``Model '%s' has different joint hierarchy than
anim '%s'`` (a drop error; docs/engine.md §6.1, checklist X03). The animator composes the
anim's parent-relative joints down the mesh's parent list (§5.1), so a different hierarchy would
put limbs in the wrong place.

Example
-------
```text
mesh joints:     1 "Lhip" 0   2 "Lknee" 1
anim hierarchy:  1 "Lhip" 0   2 "Lknee" 0      (joint 2's parent differs)
```

Use instead
-----------
```text
mesh joints:     1 "Lhip" 0   2 "Lknee" 1
anim hierarchy:  1 "Lhip" 0   2 "Lknee" 1
```
"""
from __future__ import annotations

from typing import Iterator

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext
from rules.pair import MAX_JOINT_FINDINGS, joint_lists, mesh_name


def _label(names, p):
    return f"{p} ({names[p]!r})" if 0 <= p < len(names) else str(p)


@rule(code="MD603", name="anim-joint-parent-mismatch", severity="error", targets=("pair",),
      help="Export the anim from the same skeleton as the mesh (same parents, in the same order)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if ctx.mesh is None:
        return
    got = joint_lists(ctx)
    if got is None:
        return
    anames, ap, h, mnames, mp = got
    bad = [i for i in range(len(ap)) if int(ap[i]) != int(mp[i])]
    if not bad:
        return
    mesh = mesh_name(ctx)

    def detail(i):
        return (f"joint {i} ({anames[i]!r}) has parent {_label(anames, int(ap[i]))} in the anim but "
                f"{_label(mnames, int(mp[i]))} in {mesh}")

    if len(bad) <= MAX_JOINT_FINDINGS:
        for i in bad:
            yield Finding(f"Joint hierarchy does not match: {detail(i)}", start=int(h.offsets[i]),
                          token=h.TOKENS["parent"], path=h.row_path(i, "parent"))
        return
    i = bad[0]
    yield Finding(f"Joint hierarchy does not match at {len(bad)} of {len(ap)} joints (first: {detail(i)})",
                  start=int(h.offsets[i]), token=h.TOKENS["parent"], path=h.row_path(i, "parent"))
