"""The hierarchy's flags do not account for exactly numAnimatedComponents values.

What it does
------------
Adds up the component bits set in the flags of all ``hierarchy`` joints and reports the
``numAnimatedComponents`` header value when the sum differs from it.

Why it matters
--------------
The engine does not require the two to match (docs/engine.md §3.3): extra values are
never read and missing ones are read from the wrong place, so the file loads but either carries
dead data or animates joints with other joints' values. id's exporter always writes
numAnimatedComponents = Σ popcount (docs/engine.md §9.1, checklist A13), so a difference
points at a broken exporter or a hand edit.

Example
-------
```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 4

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
	0 0 1 0
}

frame 1 {
	0 0 2 0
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

Fix
---
Safe, when every frame holds exactly the number of components the flags animate: sets
``numAnimatedComponents`` to it (only the header was wrong). Otherwise no fix.

For example, this file:

```md5anim
MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 4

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

is fixed to:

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


from rules._shared.anim import num_animated_components, spans
from rules._shared.text import plural
from rules._shared.fixes import integer, replace_scalar
from rules.base import Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD503", name="animated-components-mismatch", severity="warning", targets=("md5anim",), fix="sometimes",
      help="Set numAnimatedComponents to the number of components the flags animate")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    sp = spans(ctx)
    nac = num_animated_components(ctx)
    if sp is None or nac is None or nac < 0 or not (sp.readable & sp.flags_valid).all():
        return
    declared = ctx.declared_joints
    if declared is not None and declared != len(sp.pop):
        return   # hierarchy-count-mismatch already says the hierarchy is incomplete
    total = int(sp.pop[sp.flags_valid].sum())
    if total != nac:
        sc = ctx.doc.num_animated_components
        fr = ctx.doc.frames
        fix = None
        if fr is not None and len(fr) and (fr.counts == total).all():
            # every frame holds what the flags animate: only the header is wrong
            fix = Fix(f"Set numAnimatedComponents to {total}", safe=True, edits=(replace_scalar(sc, integer(total)),))
        yield Finding(f"numAnimatedComponents is {nac} but the hierarchy flags animate {plural(total, 'component')}",
                      start=sc.offset, end=sc.end, path="numAnimatedComponents", fix=fix)
