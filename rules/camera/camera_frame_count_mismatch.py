"""The camera block holds a different number of frames than numFrames.

What it does
------------
Counts the ``( x y z ) ( qx qy qz ) fov`` lines of the ``camera`` block and compares them with
numFrames (when numFrames is valid and the file was read to its end).

Why it matters
--------------
The loader reads exactly numFrames camera lines and then expects ``}``: fewer lines fail with
``expected '(' but found '}'``, more with ``expected '}' but found '('`` (drop errors;
docs/engine.md §1.6 and §4.1, checklist C06).

Example
-------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 3
frameRate 24
numCuts 0

cuts {
}

camera {
	( 0 0 64 ) ( 0 0 0 ) 90
	( 8 0 64 ) ( 0 0 0.0871557427 ) 90
}
```

Use instead
-----------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 2
frameRate 24
numCuts 0

cuts {
}

camera {
	( 0 0 64 ) ( 0 0 0 ) 90
	( 8 0 64 ) ( 0 0 0.0871557427 ) 90
}
```
"""
from __future__ import annotations

from typing import Iterator


from rules.base import Finding, NoOptions, rule
from rules.camera import valid_frames
from rules.context import LintContext


@rule(code="MD706", name="camera-frame-count-mismatch", severity="error", targets=("md5camera",),
      help="Set numFrames to the number of camera frames")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    frames = valid_frames(ctx.doc)
    cam = ctx.doc.camera
    if frames is None or cam is None or not ctx.doc.complete or len(cam) == frames:
        return
    s = ctx.doc.num_frames
    n = len(cam)
    if n > frames:
        yield Finding(f"The camera block has {n} frames but numFrames is {frames}: the engine expects '}}' after "
                      f"frame {frames - 1} and fails", start=int(cam.offsets[frames]), path=cam.row_path(frames))
    else:
        yield Finding(f"The camera block has {n} frames but numFrames is {frames}: the engine fails when it "
                      "reaches '}'", start=s.offset, end=s.end, path="numFrames")
