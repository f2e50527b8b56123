"""Camera cuts are not in strictly ascending order.

What it does
------------
Reports the first cut of each place where a cut is not larger than the one before it (a repeated
or out-of-order cut).

Why it matters
--------------
The engine does not check the order, but playback (``idCameraAnim::GetViewParms``) walks the cuts
assuming they are sorted and skips one stored frame per cut at or before the current frame. Unsorted
or duplicate cuts make it skip the wrong frames, so the camera jumps (docs/engine.md §4.4,
checklist C05).

Example
-------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 5
frameRate 24
numCuts 2

cuts {
	3
	2
}

camera {
	( 0 0 64 ) ( 0 0 0 ) 90
	( 8 0 64 ) ( 0 0 0.0871557427 ) 90
	( 16 0 64 ) ( 0 0 0.1736481777 ) 90
	( -128 32 80 ) ( 0 0 0.7071067691 ) 75
	( -120 32 80 ) ( 0 0 0.7071067691 ) 75
}
```

Use instead
-----------
```md5camera
MD5Version 10
commandline "camera cam1 -game Doom"

numFrames 5
frameRate 24
numCuts 2

cuts {
	2
	3
}

camera {
	( 0 0 64 ) ( 0 0 0 ) 90
	( 8 0 64 ) ( 0 0 0.0871557427 ) 90
	( 16 0 64 ) ( 0 0 0.1736481777 ) 90
	( -128 32 80 ) ( 0 0 0.7071067691 ) 75
	( -120 32 80 ) ( 0 0 0.7071067691 ) 75
}
```
"""
from __future__ import annotations

from typing import Iterator


from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD705", name="camera-cuts-not-ascending", severity="warning", targets=("md5camera",),
      help="Sort the cuts in ascending order and drop repeats")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    prev = None
    for i, c in enumerate(ctx.doc.cuts):
        v = c.int_value
        if v is None:
            continue
        if prev is not None and v <= prev:
            what = "repeats" if v == prev else "comes after"
            yield Finding(f"Camera cut {i} (frame {v}) {what} cut frame {prev}; cuts must be strictly ascending",
                          start=c.offset, end=c.end, path=f"cuts[{i}]")
        prev = v if prev is None else max(prev, v)
