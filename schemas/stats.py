"""What a document holds, for a report's one-line summary (``FileReport.stats``)."""
from __future__ import annotations

from schemas.document import AnimDocument, CameraDocument, Document, MeshDocument
from schemas.report import FileStats


def _int(scalar) -> int | None:
    return scalar.int_value if scalar is not None else None


def file_stats(doc: Document) -> FileStats:
    size = len(doc.source.data)
    if isinstance(doc, MeshDocument):
        return FileStats(joints=len(doc.joints) if doc.joints is not None else None, meshes=len(doc.meshes),
                         verts=sum(len(m.verts) for m in doc.meshes), tris=sum(len(m.tris) for m in doc.meshes),
                         weights=sum(len(m.weights) for m in doc.meshes), bytes=size)
    if isinstance(doc, AnimDocument):
        frames = len(doc.frames) if doc.frames is not None else None
        rate = _int(doc.frame_rate)
        duration = (frames - 1) / rate if frames and rate and rate > 0 else None
        return FileStats(joints=len(doc.hierarchy) if doc.hierarchy is not None else None, frames=frames,
                         frame_rate=rate, duration=duration, animated_components=_int(doc.num_animated_components), bytes=size)
    if isinstance(doc, CameraDocument):
        frames = len(doc.camera) if doc.camera is not None else None
        rate = _int(doc.frame_rate)
        duration = (frames - 1) / rate if frames and rate and rate > 0 else None
        return FileStats(frames=frames, frame_rate=rate, duration=duration, cuts=len(doc.cuts), bytes=size)
    return FileStats(bytes=size)
