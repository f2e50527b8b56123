"""Content after the last block, which the engine never reads

What it does
------------
Reports tokens after the last block the engine reads (the last mesh of an md5mesh, the last
frame of an md5anim, the camera block of an md5camera).

Why it matters
--------------
The loaders stop after the last expected block, so anything after it is ignored silently
(docs/engine.md §1.6, checklist H05). It is usually a leftover from editing or a broken
concatenation of two files.

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}

mesh {
	shader "models/box"
	numverts 3
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	numtris 1
	tri 0 0 2 1
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
}
```

Use instead
-----------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}

mesh {
	shader "models/box"
	numverts 3
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	numtris 1
	tri 0 0 2 1
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```

Fix
---
Unsafe. Deletes everything after the last block. The engine never reads it, but it may be something
a person meant to keep (a second mesh pasted after the first, notes), so the fix is only applied
with ``--unsafe-fixes``.
"""
from __future__ import annotations

from typing import Iterator

from dataclasses import replace

from rules._shared.reader import READER_TARGETS, reader_findings
from rules.base import Edit, Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD012", name="trailing-content", severity="info", targets=READER_TARGETS, fix="always",
      help="Delete the content after the last block, or turn it into a comment")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    found = list(reader_findings(ctx, "trailing-content"))
    if not found:
        return
    data = ctx.doc.source.data
    start = min(f.start for f in found)
    keep = data[:start]
    ending = b"\r\n" if b"\r\n" in data[:4096] else b"\n"
    text = b"" if not keep.strip() or keep.endswith((b"\n", b"\r")) else ending
    # unsafe: the engine never reads it, but it deletes what someone may have meant to keep
    fix = Fix("Delete everything after the last block", safe=False, edits=(Edit(start, len(data), text),))
    for f in found:
        yield replace(f, fix=fix)
