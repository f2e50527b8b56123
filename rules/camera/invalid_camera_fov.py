"""A camera frame's field of view is not in (0, 180) degrees.

What it does
------------
Reports camera lines whose ``fov`` (horizontal, degrees) is 0 or less, or 180 or more.

Why it matters
--------------
The engine does not range-check the fov: it lerps it and passes it to ``CalcFov``, where a value
<= 0 or >= 180 gives a broken projection (docs/engine.md §4.4, checklist C07).

Example
-------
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
	( 8 0 64 ) ( 0 0 0.0871557427 ) 180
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

import numpy as np

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD708", name="invalid-camera-fov", severity="warning", targets=("md5camera",),
      help="Give the frame a field of view between 0 and 180 degrees")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    cam = ctx.doc.camera
    if cam is None or not len(cam):
        return
    fov = cam.col("fov")
    with np.errstate(invalid="ignore"):
        bad = (fov <= 0) | (fov >= 180)
    for i in np.flatnonzero(bad).tolist():
        yield Finding(f"Camera frame {i} has fov {fov[i]:.6g}, outside (0, 180) degrees",
                      start=int(cam.offsets[i]), token=cam.TOKENS["fov"], path=cam.row_path(i, "fov"))
