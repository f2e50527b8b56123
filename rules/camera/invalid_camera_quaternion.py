"""A camera frame's orientation has x²+y²+z² > 1 + tolerance.

What it does
------------
Reports camera lines whose quaternion x, y, z have a squared length above 1 plus the tolerance.
(The skeleton rule invalid-quaternion covers md5mesh joints and md5anim baseframes and frames;
this one covers md5camera.)

Why it matters
--------------
The engine rebuilds w as sqrt(|1 - x² - y² - z²|) without normalising (``idCQuat::ToQuat``), so
such a quaternion is not unit length and the view axis gets scaled and skewed, with no warning
(docs/engine.md §4.4 and §5.2, checklist C08).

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
	( 8 0 64 ) ( 0.8 0 0.8 ) 90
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

Fix
---
Unsafe. Scales x, y and z of the frame's orientation to unit length, rounded toward zero. That is
the view the exporter meant, but the engine used the non-unit quaternion.

The example, fixed:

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
	( 8 0 64 ) ( 0.707106 0 0.707106 ) 90
}
```

Options
-------
``tolerance`` (default 1e-4): how far x²+y²+z² may exceed 1 before it is reported.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from rules._shared.tolerance import beyond
from rules._shared.fixes import rescale
from rules.base import Finding, rule
from rules.context import LintContext


class Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    tolerance: float = Field(default=1e-4, ge=0, description="allowed excess of x²+y²+z² over 1")


@rule(code="MD709", name="invalid-camera-quaternion", severity="warning", targets=("md5camera",), fix="always", options=Options,
      help="Normalise the orientation (x, y, z of a unit quaternion) before writing it")
def check(ctx: LintContext, options: Options) -> Iterator[Finding]:
    cam = ctx.doc.camera
    if cam is None or not len(cam):
        return
    q = cam.cols("qx", "qy", "qz")
    n2 = (q * q).sum(axis=1)
    with np.errstate(invalid="ignore"):
        bad = beyond(n2, 1.0 + options.tolerance)
    for i in np.flatnonzero(bad).tolist():
        yield Finding(f"Camera frame {i} has an orientation with x²+y²+z² = {n2[i]:.6g} > 1 (not a unit "
                      "quaternion; the engine does not normalise it)",
                      start=int(cam.offsets[i]), token=cam.TOKENS["qx"], path=cam.row_path(i, "qx"),
                      fix=rescale(ctx.doc.source.data, cam, i, f"Scale camera frame {i}'s orientation to unit length"))
