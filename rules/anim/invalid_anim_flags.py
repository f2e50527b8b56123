"""A hierarchy joint's anim flags are outside 0..63.

What it does
------------
Reports every ``hierarchy`` joint whose flags (the third number) have a bit other than the six
component bits Tx Ty Tz Qx Qy Qz set, including every negative value.

Why it matters
--------------
``idMD5Anim::LoadAnim`` stops the load with the fatal ``Invalid anim bits: %d`` when
``animBits & ~63`` is not 0 (docs/engine.md §3.2, §6.2, checklist A09). assimp only logs
``Invalid flag combination in hierarchy section`` and vkQuake rejects the joint with
``joint has unsupported flags`` (docs/engine.md §7.2, §7.4).

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 3

hierarchy {
	"origin" -1 0 0
	"body" 0 71 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
}

frame 0 {
	0 0 1
}

frame 1 {
	0 0 2
}
```

Use instead
-----------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 3

hierarchy {
	"origin" -1 0 0
	"body" 0 7 0
}

bounds {
	( -1 -1 -1 ) ( 1 1 2 )
	( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
	( 0 0 0 ) ( 0 0 0 )
	( 0 0 1 ) ( 0 0 0 )
}

frame 0 {
	0 0 1
}

frame 1 {
	0 0 2
}
```
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.anim import joint_label, spans
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD501", name="invalid-anim-flags", severity="error", targets=("md5anim",),
      help="Set the joint's flags to a value in 0..63 (one bit per animated component)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    sp = spans(ctx)
    if sp is None:
        return
    h = ctx.doc.hierarchy
    for i in np.flatnonzero(sp.readable & ~sp.flags_valid).tolist():
        yield Finding(f"{joint_label(h.names, i).capitalize()} has anim flags {int(sp.flags[i])} "
                      f"(expected 0..63)",
                      start=int(h.offsets[i]), token=h.TOKENS["flags"], path=h.row_path(i, "flags"))
