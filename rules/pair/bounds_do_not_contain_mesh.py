"""The anim's bounds do not contain the mesh skinned with that frame's pose.

What it does
------------
Skins the mesh with every frame's pose exactly as the engine does (docs/engine.md §5: the
baseframe with the frame's components applied in flag-bit order, w recomputed from the mixed x, y,
z, joints composed down the mesh's parent list, each vertex the bias-weighted sum of its weights'
positions) and compares the result with that frame's ``bounds`` entry. A frame offends when the
skinned mesh extends beyond its bounds by more than the tolerance on some axis. One diagnostic per
anim names the worst frame, the side (for example ``+x``) and the amount, and counts the offending
frames.

The test is the engine's (§5.5): ``idMD5Anim::LoadAnim`` subtracts the root joint's baseframe
translation from the root's translation in every frame, while the bounds stay as written
(``idMD5Anim::GetBounds`` and ``idAnimBlend::AddBounds`` only take off and put back the root motion
that remains). So the mesh is skinned with the root translation less ``baseframe[0]``'s, and must
lie inside ``bounds[f]``. Files whose root starts at the origin (id's Maya exporter moves joint 0
there) are unaffected; for the others, bounds written relative to the root's base position are
correct, and bounds written around the pose as the file's numbers place it are off by that
position. Vertices whose weights or joints are out of range, and anims whose skeleton does not
match the mesh, are left to the rules that report those errors.

The check is exact but fast: a conservative per-node bound of the vertices (a tree over the mesh)
clears most frames and vertices, and only the vertices it cannot clear are skinned exactly.

Why it matters
--------------
The engine never checks the bounds (docs/engine.md §3.3). It uses them as the entity's render
bounds for view-frustum, portal-area and light-interaction culling (§5.5), so bounds that do not
enclose the animated mesh make the model pop out of view, and lose its lighting and shadows, when
the bounds leave the view. ``r_checkBounds`` applies the same containment test with ε = 1 unit
(§5.5, checklist A17).

Example
-------
```text
frame 12 bounds: ( -20 -15 0 ) ( 20 15 70 )
skinned mesh at frame 12 reaches z = 74.5 (the raised arm)   -> 4.5 units beyond +z
```

Use instead
-----------
```text
frame 12 bounds: ( -20 -15 0 ) ( 20 15 75 )   (re-export, or recompute the bounds from the skinned mesh)
```

Fix
---
Safe. Moves each side of a frame's bounds that does not contain the skinned mesh out to the mesh
(skinned in the engine's frame, as the check does), rounded outward in the file's number style, plus
the ``fix_margin`` option (default 0). Sides that contained the mesh stay as written. Run ``md5lint
check --fix`` on the mesh and its anims together (a folder pairs them), or on an anim alone: its
mesh is found on disk.

Options
-------
``tolerance`` (default 1.0 unit, the engine's r_checkBounds ε): how far the skinned mesh may extend
beyond a frame's bounds before the frame counts as offending.

``fix_margin`` (default 0 units): how far beyond the skinned mesh ``--fix`` moves a side it extends.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rules._shared import skinning
from rules._shared.tolerance import beyond
from rules._shared.fixes import NumberStyle, replace_token
from rules._shared.text import plural
from rules.base import Finding, Fix, rule
from rules.context import LintContext
from rules.pair import joint_lists, mesh_name


class Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    tolerance: float = Field(default=1.0, ge=0, description="units the skinned mesh may extend beyond a "
                             "frame's bounds (the engine's r_checkBounds epsilon is 1)")
    fix_margin: float = Field(default=0.0, ge=0, description="units added around the skinned mesh when "
                              "--fix extends a frame's bounds")


def _tree(ctx: LintContext):
    """The mesh's skinning tree, built once per mesh and run (every anim of the mesh shares it)."""
    def build():
        skin = skinning.mesh_skin(ctx.mesh)
        return skinning.build_tree(skin) if skin is not None else None
    return ctx.mesh_shared("skinning.tree", build)


def excess(ctx: LintContext, tolerance: float, naive: bool = False):
    """(F, 6) excess per frame and side (exact above the tolerance), or None when not checkable."""
    got = joint_lists(ctx)
    if got is None:
        return None
    _, ap, _, _, mp = got
    if (ap != mp).any():
        return None                       # anim-joint-parent-mismatch: the pose is meaningless
    n = mp.size
    if n == 0 or mp[0] >= 0 or (mp[1:] >= np.arange(1, n)).any():
        return None                       # the mesh hierarchy itself is broken (skeleton rules)
    anim = ctx.doc
    if anim.bounds is None or not len(anim.bounds):
        return None
    tree = _tree(ctx)
    if tree is None:
        return None
    pose = skinning.pose_arrays(anim, mp)
    if pose is None:
        return None
    return skinning.frame_bounds_excess(tree, pose, mp, anim.bounds.values, tolerance, naive=naive)


@rule(code="MD604", name="bounds-do-not-contain-mesh", severity="warning", targets=("pair",),
      options=Options, fix="always",
      help="Recompute the frame's bounds from the skinned mesh (md5lint check --fix does it)")
def check(ctx: LintContext, options: Options) -> Iterator[Finding]:
    if ctx.mesh is None:
        return
    ex = excess(ctx, options.tolerance)
    if ex is None or not ex.size:
        return
    b = ctx.doc.bounds
    bad = beyond(ex, options.tolerance, b.values[: ex.shape[0]])
    frames = np.flatnonzero(bad.any(axis=1))
    if not frames.size:
        return
    worst = np.where(bad, ex, -np.inf)
    f, k = np.unravel_index(int(np.argmax(worst)), worst.shape)
    amount = float(ex[f, k])
    side = skinning.SIDES[k]
    axis = "xyz"[k % 3]
    field = ("min" if k < 3 else "max") + axis
    bound = float(b.values[f, b.FIELDS.index(field)])
    reach = bound - amount if k < 3 else bound + amount
    total = ex.shape[0]
    yield Finding(f"At frame {f} the mesh ({mesh_name(ctx)}) skinned with the frame's pose extends "
                  f"{amount:.4g} units beyond the bounds on {side} ({axis} reaches {reach:.6g}, bounds {field} "
                  f"{bound:.6g}); {frames.size} of {total} frames exceed their bounds by more than "
                  f"{options.tolerance:g} unit{'s' if options.tolerance != 1 else ''}",
                  start=int(b.offsets[f]), token=b.TOKENS[field], path=b.row_path(int(f), field),
                  fix=_extend(ctx.doc.source.data, b, ex, bad, options.fix_margin))


def _extend(data: bytes, b, ex: np.ndarray, bad: np.ndarray, margin: float) -> Fix:
    """Move each side that does not contain the skinned mesh out to the mesh (plus ``margin``),
    rounded outward in the file's number style. Safe: the sides that contained the mesh stay as
    written, and the engine now culls with a box around what it draws."""
    def edits():
        style = NumberStyle.of(data, int(b.offsets[0]))
        out = []
        for f, k in zip(*np.nonzero(bad)):
            field = b.FIELDS[k]
            bound = float(b.values[f, k])
            if k < 3:
                text = style.floor(bound - float(ex[f, k]) - margin)
            else:
                text = style.ceil(bound + float(ex[f, k]) + margin)
            out.append(replace_token(data, b.offsets[f], b.TOKENS[field], text))
        return out
    n = int(bad.any(axis=1).sum())
    return Fix(f"Extend the bounds of {plural(n, 'frame')} to the skinned mesh", safe=True, edits=edits)
