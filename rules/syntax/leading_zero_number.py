"""An integer written with a leading zero, which the engine reads as octal

What it does
------------
Reports integers such as `010` or `08` that start with a `0` followed by a digit.

Why it matters
--------------
idLexer reads a leading `0` as an octal prefix: `010` is 8, and `08` is not octal at all and
becomes the two tokens `0` and `8` (docs/engine.md §1.5, checklist L06). Counts and indices
written this way silently mean something else, or break the record.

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
	vert 2 ( 0 1 ) 02 1
	numtris 1
	tri 0 0 2 1
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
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
Safe. Writes the number as the decimal value the engine reads (``010`` becomes ``8``): what the
engine does is unchanged and the octal trap is gone. A number that is not valid octal (``08``, which
the engine splits into two tokens) has no fix.
"""
from __future__ import annotations

from typing import Iterator

from dataclasses import replace

from rules._shared.fixes import integer
from rules._shared.reader import READER_TARGETS, reader_findings
from rules.base import Edit, Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD010", name="leading-zero-number", severity="warning", targets=READER_TARGETS, fix="sometimes",
      help="Drop the leading zero (the engine reads '010' as 8)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    data = ctx.doc.source.data
    for f in reader_findings(ctx, "leading-zero-number"):
        text = data[f.start:f.end]
        if text.isdigit() and set(text) <= set(b"01234567"):
            # written as the value the engine reads (safe: its reading is unchanged, the octal trap gone)
            value = int(text, 8)
            f = replace(f, fix=Fix(f"Write {text.decode()} as {value}, the value the engine reads", safe=True,
                                   edits=(Edit(f.start, f.end, integer(value)),)))
        yield f
