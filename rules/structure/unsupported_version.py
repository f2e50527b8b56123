"""`MD5Version` is not 10

What it does
------------
Reports a version other than 10, naming the variant where it is known: 6 is the Doom 3 alpha
layout (2002), 11 and 12 are later extensions, and a version 6 body under a version 10 header is
recognised too. The body of such a file is not checked further, so one diagnostic is reported
instead of a cascade.

Why it matters
--------------
The engine fails with `Invalid version %d.  Should be version %d` for any version but 10
(docs/engine.md §2.2, §3.2, §6.2); the alpha and extension layouts differ throughout
(docs/engine.md §8, checklist H02).

Example
-------
```md5mesh
MD5Version 11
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

Options
-------
- `check_structure` (default `false`): also check the structure of an MD5Version 6 file or body
  (counts, numbering, bone parents by name, weight/vertex references, channel attributes and key
  counts), reported under this rule, for tools that convert the alpha layout to version 10.
"""
from __future__ import annotations

from typing import Iterator

from pydantic import BaseModel, ConfigDict, Field

from rules._shared.reader import READER_TARGETS, reader_findings
from rules.base import Finding, rule
from rules.context import LintContext


class Options(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    check_structure: bool = Field(
        default=False,
        description="Also check the structure of an MD5Version 6 (Doom 3 alpha) file or body: counts "
                    "against records, record numbering, bone parents, weight and vertex references, "
                    "channel attributes and key counts (for tools that convert v6 to v10).")


@rule(code="MD101", name="unsupported-version", severity="error", targets=READER_TARGETS, options=Options,
      help="Re-export the model as MD5Version 10 (Doom 3 loads no other version)")
def check(ctx: LintContext, options: Options) -> Iterator[Finding]:
    yield from reader_findings(ctx, "unsupported-version")
    if options.check_structure:
        for i in ctx.doc.variant_issues:
            yield Finding(i.message, start=i.start, end=i.end, path=i.path)
