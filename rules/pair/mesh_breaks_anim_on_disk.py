"""An anim on disk that pairs with this mesh no longer binds to it.

What it does
------------
When the disk may be read (the command line, pre-commit, CI; never the REST service), a checked
md5mesh is also checked against the anims on disk that pair with it and are not among the checked
files: the anims in its folder, those a ``.def`` model decl lists with it and those its
``[tool.md5lint.pairs]`` entry names, each kept only when its own pairing picks this mesh (the
same order as for a checked anim: configuration, .def, folder, file-name prefix). For each such
anim it compares the skeletons as the engine does when it binds an anim: the joint count, then joint
by joint the name and the parent. An anim that does not bind gets one diagnostic, located at the
first mismatch in this mesh (``numJoints``, or the joint's name or parent), naming the anim's path,
how it paired, the first mismatch and how many joints differ. Only each anim's header and
hierarchy are read.

Anims among the checked files are reported on their own (MD601-MD603, located in the anim), never
here, so one broken binding is one diagnostic.

Why it matters
--------------
Changing a skeleton (renaming, adding, removing or re-parenting a joint) breaks every anim exported
from the old rig, but those anims did not change, so a pre-commit hook, which checks only the
staged files, would pass. The engine then refuses each of them at map load with ``Model has
different # of joints than anim``, ``joint names don't match`` or ``different joint hierarchy``
(a drop error in Doom 3, dhewm3 and Quake 4; docs/engine.md §6.1, checklist X01-X03).

Example
-------
```text
zfat.md5mesh (staged):          joint 12 renamed "Lupperarm" -> "L_upperarm"
zfat_walk1.md5anim (on disk):   joint 12 "Lupperarm"
-> zfat.md5mesh:14:2: MD605 error: Anim zfat_walk1.md5anim (on disk, paired by folder) no longer
   binds to this mesh: joint 12 is 'L_upperarm' here but 'Lupperarm' in the anim ...
```

Use instead
-----------
```text
Re-export the anims from the changed rig (or keep the joint names, order and parents), and
commit them with the mesh.
```
"""
from __future__ import annotations

from typing import Iterator

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext
from rules.pair import MeshSideContext, counts, joint_lists, readable

_REFUSALS = {"count": "Model has different # of joints than anim", "name": "joint names don't match",
             "parent": "different joint hierarchy"}


def _label(names, p: int) -> str:
    return f"{p} ({names[p]!r})" if 0 <= p < len(names) else str(p)


def first_mismatch(ctx: LintContext):
    """(what, joint index or None, detail, joints that differ) of the first binding mismatch of an
    anim-side context, in the engine's order; None when the anim binds (or cannot be compared)."""
    if not (readable(ctx.doc) and readable(ctx.mesh)) or ctx.doc.hierarchy is None or ctx.mesh.joints is None:
        return None
    c = counts(ctx)
    if c is None:
        return None
    if c[0] != c[1]:
        return "count", None, f"this mesh has {c[1]} joints but the anim has {c[0]}", None
    got = joint_lists(ctx)
    if got is None:
        return None
    anames, ap, _, mnames, mp = got
    bad = [i for i in range(len(anames)) if anames[i] != mnames[i] or int(ap[i]) != int(mp[i])]
    if not bad:
        return None
    i = bad[0]
    if anames[i] != mnames[i]:
        case = " (they differ only in case; the engine compares case-sensitively)" \
            if anames[i].lower() == mnames[i].lower() else ""
        return "name", i, f"joint {i} is {mnames[i]!r} here but {anames[i]!r} in the anim{case}", len(bad)
    return "parent", i, (f"joint {i} ({mnames[i]!r}) has parent {_label(mnames, int(mp[i]))} here but "
                         f"{_label(anames, int(ap[i]))} in the anim"), len(bad)


@rule(code="MD605", name="mesh-breaks-anim-on-disk", severity="error", targets=("pair",),
      help="Re-export the anims on disk from the changed skeleton, or keep the skeleton the anims were made for")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not isinstance(ctx, MeshSideContext):
        return
    mesh = ctx.doc
    for anim in ctx.disk_anims:
        got = first_mismatch(ctx.anim_side(anim))
        if got is None:
            continue
        what, i, detail, ndiff = got
        more = f"; {ndiff} of {len(mesh.joints)} joints differ" if ndiff and ndiff > 1 else ""
        message = (f"Anim {anim.path} (on disk, paired by {anim.how}) no longer binds to this mesh: {detail}"
                   f"{more}. The engine refuses it ('{_REFUSALS[what]}')")
        if what == "count":
            s = mesh.num_joints
            start, end = (s.offset, s.end) if s is not None else (0, None)
            yield Finding(message, start=start, end=end, path="numJoints")
        else:
            j = mesh.joints
            yield Finding(message, start=int(j.offsets[i]), token=0 if what == "name" else j.TOKENS["parent"],
                          path=j.row_path(i, what))
