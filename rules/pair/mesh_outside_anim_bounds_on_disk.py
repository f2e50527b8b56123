"""This mesh, skinned with an anim on disk that pairs with it, leaves that anim's bounds.

What it does
------------
The bounds check of MD604 bounds-do-not-contain-mesh, run from the mesh's side against the anims
on disk that pair with it (see MD605 mesh-breaks-anim-on-disk for which anims those are). It needs
the whole anims, so it runs only with ``disk-bounds = true`` in the configuration or
``--disk-bounds`` on the command line; otherwise only the anims' headers and hierarchies are read
and this rule finds nothing. One diagnostic per anim whose bounds do not contain the mesh skinned
with the frame's pose (beyond the tolerance), located at this mesh's ``joints`` block and naming
the anim, the worst frame, the side and the amount. Anims that do not bind (MD605) are not checked.

Why it matters
--------------
A mesh change that makes the model larger than the bounds its anims store makes the model pop out
of view and lose its lighting and shadows when those bounds leave the view (docs/engine.md
§5.5); the anims did not change, so checking only the staged mesh would not notice.

Example
-------
```text
zfat.md5mesh (staged): the belly now reaches x = 31
zfat_idle1.md5anim (on disk): frame 0 bounds maxx 27.5
-> zfat.md5mesh: MD606 warning: ... extends 3.5 units beyond the bounds of zfat_idle1.md5anim ...
```

Use instead
-----------
```text
Re-export the anims (or recompute their bounds) after changing the mesh, and commit them with it.
```

Options
-------
``tolerance`` (default 1.0 unit, the engine's r_checkBounds ε): how far the skinned mesh may extend
beyond a frame's bounds before the frame counts as offending.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rules._shared import skinning
from rules._shared.tolerance import beyond
from rules.base import Finding, rule
from rules.context import LintContext
from rules.pair import MeshSideContext
from rules.pair.bounds_do_not_contain_mesh import excess
from rules.pair.mesh_breaks_anim_on_disk import first_mismatch


class Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    tolerance: float = Field(default=1.0, ge=0, description="units the skinned mesh may extend beyond a "
                             "frame's bounds (the engine's r_checkBounds epsilon is 1)")


@rule(code="MD606", name="mesh-outside-anim-bounds-on-disk", severity="warning", targets=("pair",),
      options=Options,
      help="Recompute the anim's bounds for the changed mesh (md5lint check --fix on the anim)")
def check(ctx: LintContext, options: Options) -> Iterator[Finding]:
    if not isinstance(ctx, MeshSideContext) or ctx.doc.joints is None:
        return
    for anim in ctx.disk_anims:
        sub = ctx.anim_side(anim)
        if anim.doc.bounds is None or first_mismatch(sub) is not None:
            continue
        ex = excess(sub, options.tolerance)
        if ex is None or not ex.size:
            continue
        bad = beyond(ex, options.tolerance, anim.doc.bounds.values[: ex.shape[0]])   # as MD604 decides
        frames = np.flatnonzero(bad.any(axis=1))
        if not frames.size:
            continue
        f, k = np.unravel_index(int(np.argmax(np.where(bad, ex, -np.inf))), ex.shape)
        yield Finding(f"Skinned with frame {f} of {anim.path} (on disk, paired by {anim.how}), this mesh "
                      f"extends {float(ex[f, k]):.4g} units beyond that frame's bounds on {skinning.SIDES[k]}; "
                      f"{frames.size} of {ex.shape[0]} frames exceed their bounds by more than "
                      f"{options.tolerance:g} unit{'s' if options.tolerance != 1 else ''}",
                      start=ctx.doc.joints.start, end=ctx.doc.joints.start + len("joints"), path="joints")
