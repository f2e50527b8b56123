"""Structural paths for byte offsets: every reader issue gets a path such as ``meshes[1].weights[57]``."""
from __future__ import annotations

import numpy as np

from schemas.document import AnimDocument, CameraDocument, Document, MeshDocument


def _row(block, off: int) -> str | None:
    if block is None or len(block.offsets) == 0 or off < block.offsets[0]:
        return None
    i = int(np.searchsorted(block.offsets, off, side="right")) - 1
    return block.row_path(i)


def _best(off: int, candidates) -> str | None:
    """The candidate block whose latest record starts at or before ``off``."""
    best, best_at = None, -1
    for block in candidates:
        if block is None or len(block.offsets) == 0 or off < block.offsets[0]:
            continue
        i = int(np.searchsorted(block.offsets, off, side="right")) - 1
        at = int(block.offsets[i])
        if at > best_at:
            best, best_at = block.row_path(i), at
    return best


def _header(doc: Document, off: int, names: tuple[str, ...]) -> str:
    best, best_at = "", -1
    for name in names:
        sc = getattr(doc, name, None)
        if sc is not None and best_at < sc.keyword_offset <= off:
            best, best_at = _keyword(name), sc.keyword_offset
    return best


def _keyword(field: str) -> str:
    return {"version": "MD5Version", "num_joints": "numJoints", "num_meshes": "numMeshes",
            "num_frames": "numFrames", "frame_rate": "frameRate", "num_cuts": "numCuts",
            "num_animated_components": "numAnimatedComponents"}.get(field, field)


def path_at(doc: Document, off: int) -> str:
    if doc.tail_offset is not None and off >= doc.tail_offset:
        return "<after the last block>"
    if isinstance(doc, MeshDocument):
        for m in reversed(doc.meshes):
            if off >= m.offset:
                p = _best(off, (m.verts, m.tris, m.weights))
                return p or f"meshes[{m.index}]"
        if doc.joints is not None and off >= doc.joints.start:
            return _row(doc.joints, off) or "joints"
        return _header(doc, off, ("version", "commandline", "num_joints", "num_meshes")) or "MD5Version"
    if isinstance(doc, AnimDocument):
        if doc.frames is not None and len(doc.frames) and off >= doc.frames.offsets[0]:
            i = int(np.searchsorted(doc.frames.offsets, off, side="right")) - 1
            return f"frames[{i}]"
        for name in ("baseframe", "bounds", "hierarchy"):
            block = getattr(doc, name)
            if block is not None and off >= block.start:
                return _row(block, off) or name
        return _header(doc, off, ("version", "commandline", "num_frames", "num_joints", "frame_rate",
                                  "num_animated_components")) or "MD5Version"
    if isinstance(doc, CameraDocument):
        if doc.camera is not None and len(doc.camera.offsets) and off >= doc.camera.offsets[0]:
            return _row(doc.camera, off) or "camera"
        if doc.cuts_offset is not None and off >= doc.cuts_offset:
            return "cuts"
        return _header(doc, off, ("version", "commandline", "num_frames", "frame_rate", "num_cuts")) or "MD5Version"
    return ""


def with_paths(doc: Document) -> Document:
    """The document with every issue located: an issue without a path gets the path of the structure
    it sits in; messages are sentence-case."""
    out = []
    for i in doc.issues:
        upd = {}
        if not i.path:
            upd["path"] = path_at(doc, i.start)
        if i.message and i.message[0].islower():
            upd["message"] = i.message[0].upper() + i.message[1:]
        out.append(i.model_copy(update=upd) if upd else i)
    return doc.model_copy(update={"issues": out})
