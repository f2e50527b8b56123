"""A byte outside ASCII outside a string or comment

What it does
------------
Reports runs of bytes 0x80-0xFF (UTF-8 text, a byte-order mark) outside quoted strings and
comments.

Why it matters
--------------
On signed-char builds idLexer skips such bytes as whitespace, on others they are an
`unknown punctuation` error, and assimp rejects a byte-order mark before `MD5Version`
(docs/engine.md §1.1, checklist L13). The file is portable only without them.

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 1 ·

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


@rule(code="MD009", name="non-ascii-character", severity="info", targets=READER_TARGETS,
      help="Remove the byte or move it inside a quoted string or a comment (save the file as ASCII without a BOM)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    yield from reader_findings(ctx, "non-ascii-character")
