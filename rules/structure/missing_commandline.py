"""No `commandline` line after `MD5Version`

What it does
------------
Reports a file without the `commandline <token>` line that must follow `MD5Version`.

Why it matters
--------------
`commandline` is mandatory in all three formats: without it the engine fails with
`expected 'commandline' but found ...`, and when only its value is missing the next keyword is
eaten as the value and the load fails one token later (docs/engine.md §2.1, checklist H03).

Example
-------
```md5mesh
MD5Version 10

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

Fix
---
Safe. Adds ``commandline ""`` on the line after ``MD5Version`` (or an empty value after a
``commandline`` that has none). The engine refused the file; with the line it reads the rest as
written (the value is only used by id's export pipeline).
"""
from __future__ import annotations

from typing import Iterator

from dataclasses import replace

from rules._shared.fixes import line_of
from rules._shared.reader import READER_TARGETS, reader_findings
from rules.base import Edit, Finding, Fix, NoOptions, rule
from rules.context import LintContext


@rule(code="MD102", name="missing-commandline", severity="error", targets=READER_TARGETS, fix="sometimes",
      help="Add 'commandline \"\"' on the line after MD5Version")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    d = ctx.doc
    data = d.source.data
    for f in reader_findings(ctx, "missing-commandline"):
        if d.commandline is not None:           # 'commandline' without a value: give it an empty one
            at = d.commandline.keyword_offset + len(b"commandline")
            fix = Fix("Give commandline an empty value", safe=True, edits=(Edit(at, at, b' ""'),))
        elif d.version is not None:             # no commandline line: add one after MD5Version's line
            _, end = line_of(data, d.version.end)
            line = data[d.version.keyword_offset:end]
            ending = b"\r\n" if line.endswith(b"\r\n") else b"\n"
            text = (b"" if line.endswith(b"\n") else ending) + b'commandline ""' + ending
            fix = Fix("Add 'commandline \"\"' after MD5Version", safe=True, edits=(Edit(end, end, text),))
        else:
            fix = None
        yield replace(f, fix=fix)
