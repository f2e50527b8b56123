"""A frame block's number is not its position (0, 1, 2 ...)

What it does
------------
Reports the first `frame N` whose N differs from its 0-based position among the frame blocks the
engine reads, with the number of misnumbered frames. (The engine stops at the first one.)

Why it matters
--------------
The anim loader requires the number after `frame` to be the frame's position and fails with
`Expected frame number %d` otherwise (docs/engine.md §3.2, checklist A21). Frames are
numbered from 0.

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 1
frameRate 24
numAnimatedComponents 1

hierarchy {
	"origin" -1 1 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
	0
}

frame 2 {
	0.5
}
```

Use instead
-----------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 1
frameRate 24
numAnimatedComponents 1

hierarchy {
	"origin" -1 1 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
	0
}

frame 1 {
	0.5
}
```

Fix
---
Safe. Renumbers the frame blocks 0, 1, 2 ... in file order. The engine refused the file (``Expected
frame number``); the frames' values are unchanged.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.header import body_readable, engine_frames
from rules._shared.fixes import integer, replace_token
from rules.base import Finding, Fix, NoOptions, rule
from rules.context import LintContext



@rule(code="MD211", name="frame-number-mismatch", severity="error", targets=("md5anim",), fix="always",
      help="Renumber the frames 0, 1, 2 ... in file order")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    d = ctx.doc
    if d.frames is None or not body_readable(ctx):
        return
    n = engine_frames(d)
    fr = d.frames
    bad = np.flatnonzero(np.isfinite(fr.numbers_float[:n]) & (fr.numbers[:n] != np.arange(n)))
    if not bad.size:
        return
    i = int(bad[0])
    more = f"; {bad.size} of {n} frames are misnumbered" if bad.size > 1 else ""
    data = d.source.data
    fix = Fix("Renumber the frames 0, 1, 2 ...", safe=True,
              edits=lambda: [replace_token(data, fr.offsets[f], 1, integer(f)) for f in bad])
    yield Finding(f"Frame block {i} is numbered {int(fr.numbers[i])} (expected {i}); the engine fails with "
                  f"'Expected frame number {i}'{more}", start=int(fr.offsets[i]), token=1, path=f"frames[{i}].number",
                  fix=fix)
