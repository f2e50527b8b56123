"""A model decl's anim path does not end in exactly '.md5anim'.

What it does
------------
Reports an ``anim`` path whose extension is not exactly the lowercase ``md5anim``.

Why it matters
--------------
The anim manager only loads paths whose extension is exactly ``md5anim``; for any other the modelDef
warns ``Couldn't load anim '%s'`` and the decl becomes a default decl (docs/engine.md §6.3,
checklist X06).

Example
-------
```text
model monster_zfat {
    mesh models/md5/monsters/zfat/zfat.md5mesh
    anim idle models/md5/monsters/zfat/zfat_idle1.MD5ANIM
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


@rule(code="MD804", name="invalid-def-anim-extension", severity="warning", targets=("def",),
      help="End the anim path in '.md5anim' (lowercase)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for m, ref in refs(ctx.doc, "anim"):
        if not ref.path.endswith(".md5anim"):
            yield Finding(f"Model {m.name!r}: anim {ref.path!r} does not end in \x27.md5anim\x27 (lowercase); the "
                          "engine warns \x27Couldn\x27t load anim\x27 and the decl defaults",
                          start=ref.start, end=ref.end, path=f"models[{m.name}].anim")
