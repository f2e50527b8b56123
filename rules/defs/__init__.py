"""MD8xx: Doom 3 .def ``model`` declarations (docs/engine.md §6.3).

Which decl paths were looked up and not found is decided by app/pairing.py (``ctx.missing_refs``).
Decl parsing uses LEXFL_NOFATALERRORS, so every .def problem is a warning: the engine prints it and
makes the decl a default decl (§6.3).
"""

MODULES = (
    "def_mesh_not_found",
    "def_anim_not_found",
    "invalid_def_mesh_extension",
    "invalid_def_anim_extension",
)


def refs(doc, which: str):
    """(model, ref) for every mesh ('mesh') or anim path ('anim') of the decls."""
    for m in getattr(doc, "models", []):
        if which == "mesh":
            if m.mesh is not None:
                yield m, m.mesh
        else:
            for a in m.anims:
                for p in a.paths:
                    yield m, p
