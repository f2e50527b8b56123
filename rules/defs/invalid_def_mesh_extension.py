"""A model decl's mesh path does not end in exactly '.md5mesh'.

What it does
------------
Reports a ``mesh`` path whose extension is not exactly the lowercase ``md5mesh`` (for example
``.MD5MESH``, ``.md5`` or none).

Why it matters
--------------
``idDeclModelDef::Parse`` tests the extension case-sensitively and warns ``Invalid model for MD5 mesh``;
the decl becomes a default decl (docs/engine.md §6.3, checklist X06), although the renderer's
own extension test would have accepted another case.

Example
-------
```text
model monster_zfat {
    mesh models/md5/monsters/zfat/zfat.MD5MESH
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


@rule(code="MD803", name="invalid-def-mesh-extension", severity="warning", targets=("def",),
      help="End the mesh path in '.md5mesh' (lowercase)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    for m, ref in refs(ctx.doc, "mesh"):
        if not ref.path.endswith(".md5mesh"):
            yield Finding(f"Model {m.name!r}: mesh {ref.path!r} does not end in \x27.md5mesh\x27 (lowercase); the "
                          "engine warns \x27Invalid model for MD5 mesh\x27 and the decl defaults",
                          start=ref.start, end=ref.end, path=f"models[{m.name}].mesh")
