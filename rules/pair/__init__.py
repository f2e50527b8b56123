"""MD6xx: an md5anim checked against the md5mesh it is bound to (docs/engine.md §6.1, §5.5).

Pair rules run in one of two contexts (app/pairing.py decides the pairs, app/pipeline.py runs them):

* the anim side, for each checked anim with its mesh: ``ctx.doc`` = the anim, ``ctx.mesh`` = the
  mesh, ``ctx.mesh_path`` = the mesh's path; findings are located in the anim (MD601-MD604);
* the mesh side, for each checked mesh with the anims *on disk* that pair with it: a
  ``MeshSideContext`` with ``ctx.doc`` = the mesh, ``ctx.mesh`` = None and ``ctx.disk_anims`` =
  the anims (path, header + hierarchy document, how they paired); findings are located in the
  mesh (MD605, MD606). The anim-side rules return at once when ``ctx.mesh`` is None, and the
  mesh-side rules when the context is not a ``MeshSideContext``.
"""
from __future__ import annotations

from rules.context import LintContext

MODULES = (
    "anim_joint_count_mismatch",
    "anim_joint_name_mismatch",
    "anim_joint_parent_mismatch",
    "bounds_do_not_contain_mesh",
    "mesh_breaks_anim_on_disk",
    "mesh_outside_anim_bounds_on_disk",
)


class MeshSideContext(LintContext):
    """The mesh side of the pair rules: ``doc`` = the checked mesh, ``disk_anims`` = the anims on disk
    that pair with it, each with ``path``, ``doc`` (header and hierarchy, or the whole anim when it was
    read whole) and ``how`` (config, def, folder or prefix)."""

    def __init__(self, mesh, mesh_path: str, disk_anims):
        super().__init__(mesh, mesh_path=mesh_path)
        self.mesh = None            # no anim-side pair: those rules return at once
        self.disk_anims = tuple(disk_anims)

    def anim_side(self, anim) -> LintContext:
        """The anim-side context of one anim on disk against this mesh (they share the mesh's analyses)."""
        return LintContext(anim.doc, mesh=self.doc, mesh_path=self.mesh_path, mesh_cache=self.mesh_cache)

# when more than this many joints differ, one diagnostic sums them up instead of one per joint
MAX_JOINT_FINDINGS = 5


def readable(doc) -> bool:
    """The document is an MD5Version 10 file whose body was read (not another variant)."""
    return doc is not None and doc.variant is None


def mesh_name(ctx) -> str:
    import os
    return os.path.basename(ctx.mesh_path) if ctx.mesh_path else "the mesh"


def joint_lists(ctx):
    """(anim names, anim parents, anim hierarchy block, mesh names, mesh parents) when both skeletons
    are readable and have the same joint count as the engine sees it, else None."""
    anim, mesh = ctx.doc, ctx.mesh
    if not (readable(anim) and readable(mesh)) or anim.hierarchy is None or mesh.joints is None:
        return None
    if counts(ctx) is None:
        return None
    na, nm = counts(ctx)
    h, j = anim.hierarchy, mesh.joints
    if na != nm or len(h) != na or len(j) != nm:
        return None
    mp = j.ints("parent")
    mp = mp.copy()
    mp[mp < 0] = -1           # the mesh loader stores any negative parent as no parent (reported as -1)
    return h.names, h.ints("parent"), h, j.names, mp


def counts(ctx):
    """(anim joints, mesh joints): the declared numJoints, else the records read."""
    def n(doc, block):
        s = doc.num_joints
        v = s.int_value if s is not None else None
        if v is None and block is not None:
            v = len(block)
        return v
    a = n(ctx.doc, ctx.doc.hierarchy)
    m = n(ctx.mesh, ctx.mesh.joints)
    if a is None or m is None:
        return None
    return a, m
