"""LintContext: the document(s) a rule looks at, plus shared analyses computed once.

Rules must treat everything here as read-only (the documents' arrays are read-only). Shared
analyses live in ``rules/_shared/`` (one module per format area) and are cached on the context with
``ctx.shared(key, compute)``; the few every kind of rule needs (the skeleton, the joint count) are
cached properties here.
"""
from __future__ import annotations

from functools import cached_property

import numpy as np

from schemas.document import CameraDocument, Document, MeshDocument


class LintContext:
    def __init__(self, doc: Document, *, mesh: MeshDocument | None = None, mesh_path: str | None = None,
                 missing_refs: frozenset[int] = frozenset(), mesh_cache: dict | None = None):
        self.doc = doc
        self.kind = doc.kind
        # pair rules: the anim (== doc) and the mesh it is bound to
        self.mesh = mesh if mesh is not None else (doc if isinstance(doc, MeshDocument) else None)
        self.mesh_path = mesh_path
        # .def rules: offsets of the decl paths that were looked up (on disk) and not found
        self.missing_refs = missing_refs
        self.cache: dict = {}   # shared analyses by key: see ``shared``
        # analyses of the paired mesh alone, shared by every anim checked against it in one run
        self.mesh_cache = mesh_cache if mesh_cache is not None else {}

    def shared(self, key, compute):
        """Compute a shared analysis once per context: ``ctx.shared("children", lambda: ...)``."""
        if key not in self.cache:
            self.cache[key] = compute()
        return self.cache[key]

    def mesh_shared(self, key, compute):
        """An analysis of the paired mesh alone, computed once per mesh and run (pair rules)."""
        if key not in self.mesh_cache:
            self.mesh_cache[key] = compute()
        return self.mesh_cache[key]

    @property
    def camera(self) -> CameraDocument | None:
        return self.doc if isinstance(self.doc, CameraDocument) else None

    # ---- skeleton (joints of a mesh or hierarchy of an anim) ------------------------------
    @cached_property
    def skeleton(self):
        """(names, parents int64, block) of the md5mesh joints or the md5anim hierarchy."""
        d = self.doc
        block = d.joints if isinstance(d, MeshDocument) else getattr(d, "hierarchy", None)
        if block is None:
            return [], np.zeros(0, np.int64), None
        return block.names, block.ints("parent"), block

    @cached_property
    def declared_joints(self) -> int | None:
        nj = getattr(self.doc, "num_joints", None)
        return nj.int_value if nj is not None else None

    @cached_property
    def num_joints(self) -> int:
        """Joint count the engine would use: the declared count when readable, else the rows."""
        n = self.declared_joints
        return n if n is not None and n >= 0 else len(self.skeleton[0])
