"""A `/*` comment without a closing `*/`

What it does
------------
Reports a block comment that is still open at the end of the file.

Why it matters
--------------
An unterminated `/*` silently swallows the rest of the file, and the engine then fails at its
next expectation (docs/engine.md §1.2, checklist L11). Even after the last block, where the
engine has stopped reading, it is a latent defect: any edit that adds content after it breaks the
file.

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
/* exported by hand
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
/* exported by hand */
```
"""
from __future__ import annotations

from typing import Iterator

from rules._shared.reader import READER_TARGETS, reader_findings
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD004", name="unterminated-comment", severity="error", targets=READER_TARGETS,
      help="Close the comment with '*/' (or turn it into '//' line comments)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    yield from reader_findings(ctx, "unterminated-comment")
