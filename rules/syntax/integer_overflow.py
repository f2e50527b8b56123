"""An integer that does not fit in 32 bits, which the engine wraps

What it does
------------
Reports integers (decimal, hex, octal or binary) whose value is beyond the 32-bit signed range, in
any field of any format, and says the value the engine reads instead.

Why it matters
--------------
idLexer accumulates an integer token's digits in an unsigned long and ``ParseInt`` casts it to a
32-bit ``int`` (``idToken::NumberValue``, ``idToken::GetIntValue``; docs/engine.md §1.5): only
the low 32 bits count. So ``4294967297`` reads as 1 and ``2147483648`` as -2147483648. A count or
index written that way is silently another number: a huge count becomes negative (the engine
refuses the file, reported by the count rules with the value the engine reads) or small (records
go missing). md5lint judges every other rule on the engine's value.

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
	tri 4294967296 0 2 1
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


@rule(code="MD014", name="integer-overflow", severity="warning", targets=READER_TARGETS,
      help="Write the integer you mean; the engine keeps only 32 bits of it")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    yield from reader_findings(ctx, "integer-overflow")
