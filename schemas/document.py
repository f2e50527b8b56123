"""Document models of the three formats, plus what the reader noticed while reading.

Documents are frozen: the reader builds each one once and nothing changes it afterwards (their row
blocks' arrays are read-only too). ``doc.dump()`` gives the whole document as JSON for debugging
(``python -m schemas.reader FILE``).
"""
from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_serializer

from schemas.blocks import (
    BaseframeBlock,
    BoundsBlock,
    CameraBlock,
    FrameBlock,
    HierarchyBlock,
    JointBlock,
    Scalar,
    TriBlock,
    VertBlock,
    WeightBlock,
)
from schemas.source import SourceMap


class ReaderIssue(BaseModel):
    """A lexical or grammatical defect found by the reader, named by its catalogue rule."""

    model_config = ConfigDict(frozen=True)

    rule: str          # a rule name from the catalogue, e.g. "unexpected-token"
    message: str
    start: int         # byte offsets [start, end)
    end: int
    path: str = ""


class Document(BaseModel):
    model_config = ConfigDict(arbitrary_types_allowed=True, frozen=True)

    kind: Literal["md5mesh", "md5anim", "md5camera", "def", "unknown"]
    source: SourceMap
    issues: list[ReaderIssue] = Field(default_factory=list)
    version: Scalar | None = None
    commandline: Scalar | None = None
    variant: str | None = None      # set when the file is a known non-v10 layout (e.g. "v6", "v11")
    variant_issues: list[ReaderIssue] = Field(default_factory=list)  # structure of a v6 file, on request
    complete: bool = False          # the grammar was read to its end
    tail_offset: int | None = None  # first byte of content the engine ignores after the last block
    # offsets of the '//' comments that mention "md5lint:" (suppression directives); None when the
    # whole file was not lexed (then a consumer must scan the bytes itself)
    directive_offsets: list[int] | None = None
    # bytes of record sections read by the numpy fast path and by the token parser
    read_path: dict[str, int] = Field(default_factory=dict)

    @field_serializer("source")
    def _source(self, source: SourceMap) -> dict:
        return {"bytes": len(source.data)}

    def dump(self, indent: int | None = 1) -> str:
        """The whole document as JSON (arrays as lists), for debugging."""
        return self.model_dump_json(indent=indent)


class Mesh(BaseModel):
    model_config = ConfigDict(arbitrary_types_allowed=True, frozen=True)

    index: int
    offset: int                     # byte offset of the `mesh` keyword
    end: int = 0
    name: Scalar | None = None
    shader: Scalar | None = None
    num_verts: Scalar | None = None
    num_tris: Scalar | None = None
    num_weights: Scalar | None = None
    verts: VertBlock
    tris: TriBlock
    weights: WeightBlock


class MeshDocument(Document):
    kind: Literal["md5mesh"] = "md5mesh"
    num_joints: Scalar | None = None
    num_meshes: Scalar | None = None
    joints: JointBlock | None = None
    meshes: list[Mesh] = Field(default_factory=list)


class AnimDocument(Document):
    kind: Literal["md5anim"] = "md5anim"
    num_frames: Scalar | None = None
    num_joints: Scalar | None = None
    frame_rate: Scalar | None = None
    num_animated_components: Scalar | None = None
    hierarchy: HierarchyBlock | None = None
    bounds: BoundsBlock | None = None
    baseframe: BaseframeBlock | None = None
    frames: FrameBlock | None = None


class CameraDocument(Document):
    kind: Literal["md5camera"] = "md5camera"
    num_frames: Scalar | None = None
    frame_rate: Scalar | None = None
    num_cuts: Scalar | None = None
    cuts: list[Scalar] = Field(default_factory=list)
    cuts_offset: int | None = None  # byte offset of the `cuts` keyword
    cuts_end: int | None = None     # byte offset just after the cuts block's '}' (None: never closed)
    camera: CameraBlock | None = None


class UnknownDocument(Document):
    kind: Literal["unknown"] = "unknown"
