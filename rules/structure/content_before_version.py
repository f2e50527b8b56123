"""Comments, blank lines or a byte-order mark before `MD5Version`

What it does
------------
Reports anything but spaces and tabs before the ``MD5Version`` keyword at the start of the file: a
``//`` or ``/* */`` comment, blank lines, a UTF-8 byte-order mark, other whitespace.

Why it matters
--------------
Doom 3 skips all of it (its lexer treats comments and whitespace alike, docs/engine.md §1.1,
§1.2), so the file loads there. assimp does not: its parser requires ``MD5Version`` to be the first
token of the file, with only spaces or tabs before it, and rejects the file with ``Invalid MD5
file: MD5Version tag has not been found`` (docs/engine.md §7.1, §7.3, checklist H04). Tools
built on assimp (Blender importers, asset viewers, converters) then cannot open the model.

Example
-------
```md5mesh
// exported by a tool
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

Use instead
-----------
```md5mesh
MD5Version 10 // exported by a tool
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

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext

_BOM = b"\xef\xbb\xbf"


@rule(code="MD105", name="content-before-version", severity="info", targets=("md5mesh", "md5anim", "md5camera"),
      help="Start the file with MD5Version (a comment can follow it on the same line)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    v = ctx.doc.version
    if v is None or v.keyword_offset == 0:
        return
    head = ctx.doc.source.data[:v.keyword_offset]
    if not head.strip(b" \t"):
        return
    what = ("a byte-order mark" if head.startswith(_BOM) else
            "a comment" if b"//" in head or b"/*" in head else "blank lines or other whitespace")
    yield Finding(f"The file starts with {what} before MD5Version: Doom 3 skips it, but assimp refuses the "
                  "file ('MD5Version tag has not been found')", start=0, end=v.keyword_offset, path="MD5Version")
