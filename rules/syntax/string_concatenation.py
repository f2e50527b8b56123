"""Adjacent quoted strings that the md5mesh lexer joins into one

What it does
------------
Reports a quoted string directly followed (after whitespace or comments) by another quoted
string in an md5mesh, which the engine reads as a single joined string.

Why it matters
--------------
The md5mesh lexer is created without `LEXFL_NOSTRINGCONCAT`, so `"models/" "box"` is the one
token `models/box`; the md5anim and md5camera lexers keep them apart, and other loaders read two
tokens (docs/engine.md §1.4, checklist L15). The result is rarely what the writer meant.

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
	shader "models/" "box"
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


@rule(code="MD011", name="string-concatenation", severity="info", targets=READER_TARGETS,
      help="Write the name as one quoted string")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    yield from reader_findings(ctx, "string-concatenation")
