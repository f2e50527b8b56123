"""A number the engine's lexer rejects

What it does
------------
Reports numbers the engine cannot read: `nan`, `inf`, MSVC's `1.#QNAN`, `1.#IND` and `1.#INF`, a
leading `+`, an uppercase exponent (`1E-05`), a decimal comma (`0,5`), a number with two dots, and a
negative non-integer where the engine expects an integer.

Why it matters
--------------
Without `LEXFL_ALLOWFLOATEXCEPTIONS` idLexer makes every non-finite value a load error; `+5` fails
with `expected float value, found '+'`; an uppercase `E` is not an exponent, so `1.5E-05` lexes
as `1.5 E - 05` and the next ParseFloat fails; a decimal comma splits the number and fails the same
way (docs/engine.md §1.5, checklist L02-L05). assimp accepts all of these, so a file that
loads there is no proof (docs/engine.md §7.3).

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
	weight 1 0 1 ( 1E-05 0 0 )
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
	weight 1 0 1 ( 1e-05 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```
"""
from __future__ import annotations

from typing import Iterator

from rules._shared.reader import READER_TARGETS, reader_findings
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD005", name="invalid-number", severity="error", targets=READER_TARGETS,
      help="Write a plain finite decimal number (a '.' for the fraction, a lowercase 'e' for an exponent, no '+' sign)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    yield from reader_findings(ctx, "invalid-number")
