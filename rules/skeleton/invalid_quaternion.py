"""An orientation whose x, y and z cannot belong to a unit quaternion

What it does
------------
Reports orientations with x² + y² + z² > 1 + `tolerance`: md5mesh joints, md5anim baseframe
entries, and the orientation of each animated joint in every frame, which is the baseframe with the
frame's animated components applied in flag-bit order (Tx, Ty, Tz, Qx, Qy, Qz) from the joint's
start index. Frames are folded into one diagnostic per joint, at its worst frame, with the number of
frames that exceed the tolerance.

Why it matters
--------------
The engine rebuilds w as sqrt(|1 - x² - y² - z²|) and never normalises, so such an orientation
gives a non-unit quaternion and a joint matrix with scale and skew, without any warning
(docs/engine.md §2.3, §5.2, checklist M10). When only some Q components are animated, the mix
of frame and baseframe values can exceed 1 even if both are valid on their own (docs/engine.md
§3.3, §5.3, checklist A20). assimp and vkQuake clamp w to 0 instead, so the file also looks
different across loaders.

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 1
frameRate 24
numAnimatedComponents 2

hierarchy {
	"origin" -1 9 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0.8 0 )
}

frame 0 {
	0 0
}

frame 1 {
	0 0.7
}
```

Use instead
-----------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 1
frameRate 24
numAnimatedComponents 2

hierarchy {
	"origin" -1 9 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0.8 0 )
}

frame 0 {
	0 0
}

frame 1 {
	0 0.5
}
```
Fix
---
Unsafe. Scales x, y and z of a joint's orientation (md5mesh joints, md5anim baseframe) to unit
length, rounded toward zero so that x²+y²+z² stays at most 1 as written. That is the rotation the
exporter meant, but the engine drew the skewed matrix of the non-unit quaternion, so the pose
changes. Orientations that exceed 1 only once frame components are applied have no fix.

For example, this file:

```md5mesh
MD5Version 10
commandline ""

numJoints 2
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
	"body" 0 ( 0 0 1 ) ( 0.9 0.5 0.3 )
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

is fixed to:

```md5mesh
MD5Version 10
commandline ""

numJoints 2
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
	"body" 0 ( 0 0 1 ) ( 0.839254 0.466252 0.279751 )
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

Options
-------
- `tolerance` (default 1e-4): how far x²+y²+z² may exceed 1 before it is reported; exporters
  that round to 6 decimals stay well inside it.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rules._shared.skeleton import ORIENTATION, frame_quat_excess, joint_label, quat_norm2, sentence
from rules._shared.tolerance import beyond
from rules._shared.fixes import rescale
from rules.base import Finding, Fix, rule
from rules.context import LintContext


class Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    tolerance: float = Field(default=1e-4, ge=0, description="how far x²+y²+z² may exceed 1 (rounding in exporters)")


@rule(code="MD306", name="invalid-quaternion", severity="warning", targets=("md5mesh", "md5anim"), fix="sometimes",
      options=Options,
      help="Normalise the orientation (x, y, z of a unit quaternion) before writing it")
def check(ctx: LintContext, options: Options) -> Iterator[Finding]:
    names, _, _ = ctx.skeleton
    limit = 1.0 + options.tolerance
    blocks = (("joints", ctx.doc.joints, ""),) if ctx.kind == "md5mesh" else (
        ("baseframe", ctx.doc.baseframe, "Baseframe orientation of "),)
    for _, block, prefix in blocks:
        if block is None:
            continue
        n2 = quat_norm2(block)
        data = ctx.doc.source.data
        for i in np.flatnonzero(beyond(n2, limit)).tolist():
            who = joint_label(names, i)
            yield Finding(sentence(f"{prefix}{who} has x²+y²+z² = {n2[i]:.6g} (> 1 + {options.tolerance:g}); the "
                                   "engine builds a non-unit quaternion from it"),
                          start=int(block.offsets[i]), token=block.TOKENS["qx"], path=block.row_path(i, ORIENTATION),
                          fix=rescale(data, block, i, f"Scale {who}'s orientation to unit length"))
    if ctx.kind != "md5anim":
        return
    frames = ctx.doc.frames
    for e in frame_quat_excess(ctx, options.tolerance):
        also = f"; {e.frames} frames exceed the tolerance" if e.frames > 1 else ""
        yield Finding(f"{sentence(joint_label(names, e.joint))} has x²+y²+z² = {e.norm2:.6g} in frame {e.frame} "
                      f"after its animated components are applied (> 1 + {options.tolerance:g}){also}",
                      start=int(frames.brace_offsets[e.frame]), token=1 + e.component,
                      path=f"frames[{e.frame}].values[{e.component}]")
