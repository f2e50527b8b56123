"""A byte the engine's lexer rejects, or a NUL byte before the end of the content

What it does
------------
Reports bytes that cannot start any token outside a string, such as `@`, a backtick or DEL
(0x7F), and a NUL byte that comes before content the engine still has to read.

Why it matters
--------------
idLexer fails with the fatal `unknown punctuation %c` on a byte that is not in its punctuation
table (docs/engine.md §1.3), and a NUL byte ends the script, so every later expectation fails
(docs/engine.md §1.1, checklist L01, L12).

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 1 @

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


@rule(code="MD007", name="invalid-character", severity="error", targets=READER_TARGETS,
      help="Delete the byte, or move it inside a quoted string or a comment")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    yield from reader_findings(ctx, "invalid-character")
