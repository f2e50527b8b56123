"""An md5camera's numCuts is negative or larger than numFrames.

What it does
------------
Reports ``numCuts`` outside 0..numFrames (checked only when numFrames itself is valid).

Why it matters
--------------
The camera loader rejects it with ``Invalid number of camera cuts: %d`` (a drop error;
docs/engine.md §4.2, checklist C03).

Example
-------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 2
frameRate 24
numCuts 3

cuts {
	1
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
numCuts 1

cuts {
	1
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
from rules.camera import header_int, valid_frames
from rules.context import LintContext


@rule(code="MD703", name="invalid-camera-cut-count", severity="error", targets=("md5camera",),
      help="Set numCuts to the number of cuts (at most numFrames)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    n, s = header_int(ctx.doc, "num_cuts")
    frames = valid_frames(ctx.doc)
    if n is None:
        return
    if n < 0 or (frames is not None and n > frames):
        yield Finding(f"Invalid number of camera cuts: {n} (numCuts must be in 0..numFrames"
                      f"{'' if frames is None else ' = 0..' + str(frames)})",
                      start=s.offset, end=s.end, path="numCuts")
