"""The baseframe differs from frame 0 for an animated component.

What it does
------------
For every animated ``hierarchy`` joint whose span is valid, compares each animated component of
``frame 0`` with the same component of the ``baseframe`` and reports, once per file, the joints
where they differ by more than ``tolerance``: how many, the first one and the largest difference.

Why it matters
--------------
``idMD5Anim::GetSingleFrame(0)`` returns the baseframe instead of frame 0's values, and a pinned
first frame and ``ANIM_CreateMeshForAnim`` use it, so when the two differ the first frame shows
a different pose than when the anim plays (engine-behaviour.md §5.3, checklist A23). id's Maya
exporter always writes baseframe = frame 0; the nemyax Blender exporter writes the rest pose
(engine-behaviour.md §9.1, §9.2).

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 3

hierarchy {
	"origin" -1 0 0
	"body" 0 7 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
}

frame 0 {
	0 0 1.5
}

frame 1 {
	0 0 2
}
```

Use instead
-----------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 3

hierarchy {
	"origin" -1 0 0
	"body" 0 7 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
}

frame 0 {
	0 0 1
}

frame 1 {
	0 0 2
}
```

Options
-------
- ``tolerance`` (float, default 0.001): the largest accepted difference between a frame-0
  component and the baseframe component it replaces (units for translations, quaternion units
  for rotations).
"""
from __future__ import annotations

from typing import Iterator

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rules._shared.anim import BIT_NAMES, joint_label, num_animated_components, spans
from rules._shared.text import plural
from rules.base import Finding, rule
from rules.context import LintContext


class Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    tolerance: float = Field(default=1e-3, ge=0,
                             description="Largest accepted |frame 0 component - baseframe component|")


@rule(code="MD506", name="baseframe-not-frame-zero", severity="warning", targets=("md5anim",),
      options=Options)
def check(ctx: LintContext, options: Options) -> Iterator[Finding]:
    d, sp, nac = ctx.doc, spans(ctx), num_animated_components(ctx)
    if sp is None or d.baseframe is None or d.frames is None or not len(d.frames) or not nac:
        return
    fr = d.frames
    if int(fr.numbers[0]) != 0 or int(fr.starts[1] - fr.starts[0]) != nac:
        return   # frame 0 is missing or malformed: other rules say so
    n = min(len(sp.pop), len(d.baseframe))
    frame0 = fr.values[int(fr.starts[0]):int(fr.starts[1])]
    ok = (sp.readable & sp.flags_valid & (sp.pop > 0) & (sp.start >= 0) & (sp.start + sp.pop <= nac))[:n]
    bits = sp.bits[:n] & ok[:, None]
    if not bits.any():
        return
    # position of each set bit's value in frame 0: start + number of set bits before it
    pos = sp.start[:n, None] + np.cumsum(bits, axis=1) - 1
    base = d.baseframe.values[:n]                       # x y z qx qy qz: the bit order
    diff = np.zeros(bits.shape)
    diff[bits] = np.abs(frame0[pos[bits]] - base[bits])
    with np.errstate(invalid="ignore"):
        off = diff > options.tolerance
    joints = np.flatnonzero(off.any(axis=1))
    if not joints.size:
        return
    i = int(joints[0])
    k = int(np.argmax(np.where(off[i], diff[i], -1)))
    h, b = d.hierarchy, d.baseframe
    yield Finding(f"The baseframe differs from frame 0 for {plural(joints.size, 'animated joint')} (first: "
                  f"{joint_label(h.names, i)}, {BIT_NAMES[k]} {base[i, k]:.6g} in the baseframe vs "
                  f"{frame0[pos[i, k]]:.6g} in frame 0; largest difference {np.nanmax(diff):.6g} > "
                  f"{options.tolerance:g})",
                  start=int(b.offsets[i]), token=b.TOKENS[("x", "y", "z", "qx", "qy", "qz")[k]],
                  path=b.row_path(i))
