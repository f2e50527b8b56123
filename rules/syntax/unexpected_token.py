"""A token the grammar does not allow at that place

What it does
------------
Reports a token that the engine's fixed-order grammar does not accept where it appears, such as a
misspelt or wrongly cased keyword, a name where a number belongs, or a missing parenthesis. The
message says what was expected and what was found. The reader then recovers at the next record or
block, so one defect gives one diagnostic.

Why it matters
--------------
The md5mesh, md5anim and md5camera loaders are strict recursive-descent readers with no optional
sections; any token out of place stops the load with the fatal `expected '<kw>' but found '<tok>'`
(docs/engine.md §1.6). Keywords are matched case-sensitively, so `numjoints` is not
`numJoints` (docs/engine.md §1.3).

Example
-------
```md5mesh
MD5Version 10
commandline ""

numjoints 1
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


@rule(code="MD001", name="unexpected-token", severity="error", targets=READER_TARGETS,
      help="Remove or fix the token; the engine reads the records in a fixed order (see the rule's docs for the grammar)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    yield from reader_findings(ctx, "unexpected-token")
