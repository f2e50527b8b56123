"""A Git LFS pointer file instead of the model

What it does
------------
Reports a file that is a Git LFS pointer (``version https://git-lfs.github.com/spec/v1`` followed
by the object's ``oid`` and ``size``): the repository stores the model in Git LFS and the checkout
has only the small text file that points to it. Nothing else is checked in such a file.

Why it matters
--------------
The engine reads the pointer as MD5 text and fails at once (``expected 'MD5Version'``,
docs/engine.md §2.2, §1.6). The real model is missing from the checkout: CI checkouts and
clones without Git LFS installed get pointers. Fetch the files (``git lfs install`` then ``git lfs
pull``, or ``lfs: true`` in actions/checkout) before checking them.

Example
-------
```md5mesh
version https://git-lfs.github.com/spec/v1
oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393
size 213481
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


@rule(code="MD013", name="lfs-pointer", severity="error", targets=READER_TARGETS,
      help="Fetch the real file: git lfs install && git lfs pull (in CI: actions/checkout with lfs: true)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    yield from reader_findings(ctx, "lfs-pointer")
