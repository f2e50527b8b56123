"""An md5camera's frameRate is 0 or negative.

What it does
------------
Reports ``frameRate`` when it is 0 or negative.

Why it matters
--------------
The camera loader rejects ``frameRate <= 0`` with ``Invalid framerate: %d`` (a drop error;
docs/engine.md §4.2, checklist C02). Unlike the md5anim loader it also rejects 0.

Example
-------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 2
frameRate 0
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
from rules.camera import header_int
from rules.context import LintContext


@rule(code="MD702", name="invalid-camera-frame-rate", severity="error", targets=("md5camera",),
      help="Set frameRate to a positive integer")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    n, s = header_int(ctx.doc, "frame_rate")
    if n is not None and n <= 0:
        yield Finding(f"Invalid framerate: {n} (frameRate must be at least 1)",
                      start=s.offset, end=s.end, path="frameRate")
