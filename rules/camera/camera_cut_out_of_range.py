"""A camera cut is outside 1..numFrames-1.

What it does
------------
Reports every value in the ``cuts`` block below 1 or at or above numFrames (checked only when
numFrames is valid).

Why it matters
--------------
The camera loader rejects such a cut with ``Invalid camera cut`` (a drop error; docs/engine.md
§4.2, checklist C04). A cut c marks frame c as the last frame of a shot, and frame c+1 as the first
frame of the next one at the same instant (§4.3); assimp reports ``Cut references a frame out of
range`` for the same files.

Example
-------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 4
frameRate 24
numCuts 1

cuts {
	4
}

camera {
	( 0 0 64 ) ( 0 0 0 ) 90
	( 8 0 64 ) ( 0 0 0.0871557427 ) 90
	( 16 0 64 ) ( 0 0 0.1736481777 ) 90
	( -128 32 80 ) ( 0 0 0.7071067691 ) 75
}
```

Use instead
-----------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 4
frameRate 24
numCuts 1

cuts {
	2
}

camera {
	( 0 0 64 ) ( 0 0 0 ) 90
	( 8 0 64 ) ( 0 0 0.0871557427 ) 90
	( 16 0 64 ) ( 0 0 0.1736481777 ) 90
	( -128 32 80 ) ( 0 0 0.7071067691 ) 75
}
```
"""
from __future__ import annotations

from typing import Iterator


from rules.base import Finding, NoOptions, rule
from rules.camera import valid_frames
from rules.context import LintContext


@rule(code="MD704", name="camera-cut-out-of-range", severity="error", targets=("md5camera",),
      help="Move the cut into 1..numFrames-1")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    frames = valid_frames(ctx.doc)
    if frames is None:
        return
    for i, c in enumerate(ctx.doc.cuts):
        v = c.int_value
        if v is not None and (v < 1 or v >= frames):
            yield Finding(f"Invalid camera cut: cut {i} is frame {v}, outside 1..{frames - 1} (numFrames {frames})",
                          start=c.offset, end=c.end, path=f"cuts[{i}]")
