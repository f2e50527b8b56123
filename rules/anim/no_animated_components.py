"""An md5anim with no animated components (a still pose)

What it does
------------
Reports an md5anim whose ``numAnimatedComponents`` is 0: every frame is the baseframe.

Why it matters
--------------
Doom 3 accepts such an anim: the frames are empty and the pose is the baseframe (docs/engine.md
§3.1, §3.2). assimp drops it (``MD5ANIM: No frames or animated bones loaded``), so tools built on
assimp show no animation at all (docs/engine.md §7.2). If joint 0 has translation bits while
there are no components, the engine even reads past an empty array (§3.3, checklist A12; reported
by component-span-out-of-range). A one-pose anim is legitimate (a held pose); this is a portability
note.

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 1
frameRate 24
numAnimatedComponents 0

hierarchy {
	"origin" -1 0 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 1 )
	( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
}

frame 1 {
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
	"origin" -1 4 0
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
	0
}
```
"""
from __future__ import annotations

from typing import Iterator

from rules._shared.anim import num_animated_components
from rules._shared.header import body_readable
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD507", name="no-animated-components", severity="info", targets=("md5anim",),
      help="Animate at least one component (assimp drops an anim without any), if other tools must read it")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    s = ctx.doc.num_animated_components
    if s is None or not body_readable(ctx) or num_animated_components(ctx) != 0:
        return
    yield Finding("numAnimatedComponents is 0: every frame is the baseframe; Doom 3 plays it as a still pose, but "
                  "assimp drops the anim ('No frames or animated bones loaded')", start=s.offset, end=s.end,
                  path="numAnimatedComponents")
