"""A quoted string that never closes, or holds a newline

What it does
------------
Reports a `"` that is not closed on the same line.

Why it matters
--------------
idLexer fails with the fatal `newline inside string` when a string reaches the end of its line,
and with `missing trailing quote` when it reaches the end of the file (docs/engine.md §1.4).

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
	shader "models/box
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
"""
from __future__ import annotations

from typing import Iterator

from rules._shared.reader import READER_TARGETS, reader_findings
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD003", name="unterminated-string", severity="error", targets=READER_TARGETS,
      help="Close the string with a '\"' on the same line")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    yield from reader_findings(ctx, "unterminated-string")
