"""The baseframe differs from frame 0 for an animated component.

What it does
------------
For every animated ``hierarchy`` joint whose span is valid, compares the pose of ``frame 0``
(the baseframe with frame 0's components applied) with the ``baseframe``: each animated
translation component, and the orientation as a rotation (``q`` and ``-q`` are the same rotation,
which matters when w is near 0). It reports, once per file, the joints that differ by more than
``tolerance``: how many, and the first one with what moved or by how many degrees it turned.

Why it matters
--------------
``idMD5Anim::GetSingleFrame(0)`` returns the baseframe instead of frame 0's values, and a pinned
first frame and ``ANIM_CreateMeshForAnim`` use it, so when the two differ the first frame shows
a different pose than when the anim plays (docs/engine.md §5.3, checklist A23). id's Maya
exporter always writes baseframe = frame 0; the nemyax Blender exporter writes the rest pose
(docs/engine.md §9.1, §9.2).

Severity: info. The engine shows the baseframe only when a first frame is pinned (a ``frame 1``
command, or a mesh made for an anim); an anim that just plays never shows it. On real files the
rule fires on essentially every Blender export (29 of 48 anims of the test corpus), all of which
play correctly, so it is a portability note, not a warning.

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

Fix
---
Unsafe. Writes frame 0's values, as frame 0 writes them, into the baseframe for the animated
components that differ. A pinned first frame then shows frame 0's pose instead of the baseframe's.

The example, fixed:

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
	( 0 0 1.5 ) ( 0 0 0 )
}

frame 0 {
	0 0 1.5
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
from rules._shared.tolerance import beyond
from rules._shared.fixes import replace_token
from rules.base import Finding, Fix, rule
from schemas.lexer import token_spans
from rules.context import LintContext


class Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    tolerance: float = Field(default=1e-3, ge=0,
                             description="Largest accepted |frame 0 component - baseframe component|")


@rule(code="MD506", name="baseframe-not-frame-zero", severity="info", targets=("md5anim",), fix="always",
      options=Options,
      help="Write the baseframe equal to frame 0 (as id's exporter does), if the first frame may be pinned")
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
    pose0 = base.copy()                                 # frame 0 = baseframe with its components applied
    pose0[bits] = frame0[pos[bits]]
    with np.errstate(invalid="ignore"):
        moved = np.abs(pose0[:, :3] - base[:, :3])
        moved = np.where(bits[:, :3], moved, 0.0)
        # orientations compared as rotations: q and -q are the same rotation (it matters when w ~ 0)
        q0, q1 = _quat(base[:, 3:]), _quat(pose0[:, 3:])
        turn = np.minimum(np.linalg.norm(q0 - q1, axis=1), np.linalg.norm(q0 + q1, axis=1))
        turn = np.where(bits[:, 3:].any(axis=1), turn, 0.0)
        off = beyond(moved, options.tolerance, base[:, :3]).any(axis=1) | beyond(turn, options.tolerance)
    joints = np.flatnonzero(off)
    if not joints.size:
        return
    i = int(joints[0])
    h, b = d.hierarchy, d.baseframe
    if beyond(moved[i], options.tolerance, base[i, :3]).any():
        k = int(np.argmax(moved[i]))
        what = f"{BIT_NAMES[k]} {base[i, k]:.6g} in the baseframe vs {pose0[i, k]:.6g} in frame 0"
    else:
        k = 3 + int(np.argmax(np.abs(pose0[i, 3:] - base[i, 3:])))
        dot = min(1.0, abs(float(np.dot(q0[i], q1[i]))))
        what = f"orientation turned by {np.degrees(2 * np.arccos(dot)):.3g} degrees"
    fix = _copy_frame0(d.source.data, b, fr, joints, bits, pos)
    yield Finding(f"The baseframe differs from frame 0 for {plural(joints.size, 'animated joint')} (first: "
                  f"{joint_label(h.names, i)}, {what}; tolerance {options.tolerance:g}); a pinned first frame "
                  "shows the baseframe's pose",
                  start=int(b.offsets[i]), token=b.TOKENS[("x", "y", "z", "qx", "qy", "qz")[k]],
                  path=b.row_path(i), fix=fix)


_FIELDS = ("x", "y", "z", "qx", "qy", "qz")


def _copy_frame0(data: bytes, b, fr, joints, bits, pos) -> Fix:
    """Write frame 0's values, as frame 0 writes them, into the baseframe for the animated components
    of the offending joints (unsafe: a pinned first frame now shows frame 0's pose)."""
    def edits():
        values = token_spans(data, int(fr.offsets[0]), 3 + int(fr.starts[1] - fr.starts[0]))[3:]
        out = []
        for j in joints.tolist():
            for c in np.flatnonzero(bits[j]).tolist():
                s, e = values[int(pos[j, c])]
                out.append(replace_token(data, b.offsets[j], b.TOKENS[_FIELDS[c]], data[s:e]))
        return out
    return Fix("Write frame 0's values into the baseframe", safe=False, edits=edits)


def _quat(xyz: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w) with the file's convention w = -sqrt(1 - x²-y²-z²)."""
    w = -np.sqrt(np.clip(1.0 - (xyz * xyz).sum(axis=1), 0.0, None))
    return np.concatenate([xyz, w[:, None]], axis=1)
