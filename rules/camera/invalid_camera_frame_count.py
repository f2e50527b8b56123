"""An md5camera's numFrames is less than 1.

What it does
------------
Reports ``numFrames`` when it is 0 or negative.

Why it matters
--------------
The camera loader rejects it with ``Invalid number of frames: %d`` (a drop error; docs/engine.md §4.2,
checklist C01), so the cinematic that uses the camera fails to load.

Example
-------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 0
frameRate 24
numCuts 0

cuts {
}

camera {
}
```

Use instead
-----------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 1
frameRate 24
numCuts 0

cuts {
}

camera {
	( 0 0 64 ) ( 0 0 0 ) 90
}
```
"""
from __future__ import annotations

from typing import Iterator


from rules.base import Finding, NoOptions, rule
from rules.camera import header_int
from rules.context import LintContext


@rule(code="MD701", name="invalid-camera-frame-count", severity="error", targets=("md5camera",),
      help="Set numFrames to at least 1")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    n, s = header_int(ctx.doc, "num_frames")
    if n is not None and n < 1:
        yield Finding(f"Invalid number of frames: {n} (numFrames must be at least 1)",
                      start=s.offset, end=s.end, path="numFrames")
