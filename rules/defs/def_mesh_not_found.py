"""A model decl's mesh file does not exist.

What it does
------------
Reports a ``mesh`` path of a ``model`` decl that names no file among the checked files or (for files read
from disk) under the game base directory. The path is resolved as the engine does: relative to the
base directory, '\\\\' as '/', case-insensitively. Without disk access (the REST service) a path that
names none of the uploaded files is not reported, since the file may simply not have been sent.

Why it matters
--------------
A missing mesh file silently becomes the default model, and the modelDef then warns ``Model '%s'
defaulted`` (docs/engine.md §2.2 and §6.3): the monster shows up as the default box.

Example
-------
```text
model monster_zfat {
    mesh models/md5/monsters/zfat/zfatt.md5mesh     // typo: no such file
}
```

Use instead
-----------
```text
model monster_zfat {
    mesh models/md5/monsters/zfat/zfat.md5mesh
}
```
"""
from __future__ import annotations

from typing import Iterator

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext
from rules.defs import refs


@rule(code="MD801", name="def-mesh-not-found", severity="warning", targets=("def",),
      help="Fix the mesh path, relative to the game's base folder")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for m, ref in refs(ctx.doc, "mesh"):
        if ref.start in ctx.missing_refs and ref.path.lower().endswith(".md5mesh"):
            yield Finding(f"Model {m.name!r}: mesh {ref.path!r} not found (the engine uses the default model and "
                          f"warns \x27Model defaulted\x27)", start=ref.start, end=ref.end, path=f"models[{m.name}].mesh")
