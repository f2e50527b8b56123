"""A model decl's anim file does not exist.

What it does
------------
Reports an ``anim`` path of a ``model`` decl that names no file among the checked files or (for files
read from disk) under the game base directory, resolved as for the mesh (see def-mesh-not-found).

Why it matters
--------------
``idAnimManager::GetAnim`` fails with ``Couldn't load anim: '%s'``, the modelDef warns ``Couldn't load
anim '%s'`` and the decl becomes a default decl (docs/engine.md §3.2 and §6.3).

Example
-------
```text
model monster_zfat {
    mesh models/md5/monsters/zfat/zfat.md5mesh
    anim idle models/md5/monsters/zfat/zfat_idel1.md5anim   // typo
}
```

Use instead
-----------
```text
model monster_zfat {
    mesh models/md5/monsters/zfat/zfat.md5mesh
    anim idle models/md5/monsters/zfat/zfat_idle1.md5anim
}
```
"""
from __future__ import annotations

from typing import Iterator

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext
from rules.defs import refs


@rule(code="MD802", name="def-anim-not-found", severity="warning", targets=("def",),
      help="Fix the anim path, relative to the game's base folder")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for m, ref in refs(ctx.doc, "anim"):
        if ref.start in ctx.missing_refs and ref.path.endswith(".md5anim"):
            yield Finding(f"Model {m.name!r}: anim {ref.path!r} not found (the engine warns \x27Couldn\x27t load anim\x27 "
                          "and the decl defaults)", start=ref.start, end=ref.end, path=f"models[{m.name}].anim")
