"""An md5anim does not hold numFrames frame blocks

What it does
------------
Compares `numFrames` with the `frame` blocks of the file. Fewer frames is an error, reported at
`numFrames`; more is a warning, reported at the first extra frame.

Why it matters
--------------
The anim loader reads exactly numFrames frame blocks: a missing one fails with
`couldn't find expected 'frame'`, while frames after the last expected one are never read, so they
silently do not play (docs/engine.md §1.6, checklist A21).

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
Safe when frames are missing (the engine refused the file), unsafe when there are extra frames (the
engine ignores them today; raising ``numFrames`` makes them play). Sets ``numFrames`` to the frame
blocks, only when the bounds block holds as many entries.

For example, this file:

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
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
	0
}
```

is fixed to:

```md5anim
MD5Version 10
commandline ""

numFrames 1
numJoints 1
frameRate 24
numAnimatedComponents 1

hierarchy {
	"origin" -1 1 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
	0
}
```
"""
from __future__ import annotations

from typing import Iterator

from rules._shared.counts import count_mismatch
from rules._shared.header import body_readable
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD210", name="frame-count-mismatch", severity="error", targets=("md5anim",), fix="sometimes",
      help="Set numFrames to the number of frame blocks")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    d = ctx.doc
    if d.frames is not None:
        yield from count_mismatch(d.num_frames, "numFrames", d.frames.offsets, "the file", ("frame", "frames"),
                                  lambda i: f"frames[{i}]", extra_severity="warning",
                                  extra_note="; the engine ignores the extra frames", minimum=1,
                                  fixable=d.bounds is None or len(d.bounds) == len(d.frames),
                                  complete=d.frames.complete)
