"""The bounds block of an md5anim does not hold numFrames entries

What it does
------------
Compares `numFrames` with the records of the `bounds` block. Too few entries is reported at
`numFrames`, too many at the first extra entry. When the frames agree with the bounds, only
`numFrames` is wrong: frame-count-mismatch reports that once (and fixes it).

Why it matters
--------------
The anim loader reads exactly numFrames `( min ) ( max )` bounds records and then expects `}`;
too few fails with `expected '(' but found '}'` and too many at the extra `(`
(docs/engine.md §1.6, checklist A15). Real exporters get this wrong (52 bounds for 50 frames).

Example
-------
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

Fix
---
Safe. When the frames agree with ``numFrames`` and the bounds block has extra entries, deletes the
extra entries (each on its own line): the engine refused the file. Missing bounds entries are not
invented (a paired mesh could give them; add them, then use bounds-do-not-contain-mesh's fix).
"""
from __future__ import annotations

from typing import Iterator

from dataclasses import replace

from rules._shared.counts import count_mismatch
from rules._shared.fixes import line_of
from rules._shared.header import body_readable, declared
from rules.base import Edit, Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD209", name="bounds-count-mismatch", severity="error", targets=("md5anim",), fix="sometimes",
      help="Give the bounds block one entry per frame")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    if not body_readable(ctx):
        return
    d = ctx.doc
    if d.bounds is None:
        return
    frames = len(d.frames) if d.frames is not None else None
    if frames is not None and frames == len(d.bounds) and d.frames.complete:
        return          # the frames agree with the bounds: numFrames is wrong (frame-count-mismatch says so)
    for f in count_mismatch(d.num_frames, "numFrames", d.bounds.offsets, "the bounds block",
                            ("entry", "entries"), d.bounds.row_path, minimum=1, fixable=False,
                                  complete=d.bounds.complete):
        n = declared(d.num_frames)
        if f.fix is None and frames == n and len(d.bounds) > n:
            f = replace(f, fix=_drop_extra(d.source.data, d.bounds, n))
        yield f


def _drop_extra(data: bytes, b, n: int) -> Fix | None:
    """Delete the bounds entries past numFrames (safe: the frames agree with numFrames; the engine
    refused the extra entries). Only entries alone on their lines are deleted."""
    spans = [line_of(data, int(o)) for o in b.offsets[n:]]
    if any(data[s:e].strip().count(b"(") != 2 for s, e in spans):
        return None
    return Fix(f"Delete the {len(spans)} bounds entries after frame {n - 1}", safe=True,
               edits=tuple(Edit(s, e, b"") for s, e in spans))
