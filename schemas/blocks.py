"""Columnar row blocks shared by the formats.

A row block holds every numeric field of its records in one float64 matrix ``values`` of shape
(rows, fields), the byte offset of each record's first token in ``offsets``, and (for joints and
hierarchy) the names. Integer fields are stored as read (float64) so that rules can see a float
where the engine expects an integer; ``ints(field)`` gives them as the engine uses them
(truncated toward zero, as its ParseInt does).

``token_index`` maps a field to the position of its token inside the record, so a diagnostic can
point at exactly that token without a Python object per row.
"""
from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict, field_validator, model_validator


class Scalar(BaseModel):
    """A header value such as ``numverts 12``: what was read, and where."""

    model_config = ConfigDict(frozen=True)

    value: float | int | str | None = None
    offset: int = 0      # byte offset of the value token (or of the keyword when the value is missing)
    end: int = 0
    keyword_offset: int = 0
    is_float: bool = False  # a number token with a '.' or an exponent

    @property
    def int_value(self) -> int | None:
        if isinstance(self.value, (int, float)) and not isinstance(self.value, bool):
            if np.isfinite(self.value):
                return int(self.value)
        return None


class RowBlock(BaseModel):
    """Records of one block, columnar."""

    model_config = ConfigDict(arbitrary_types_allowed=True, frozen=True)

    FIELDS: ClassVar[tuple[str, ...]] = ()
    INT_FIELDS: ClassVar[tuple[str, ...]] = ()
    # token position of each field inside its record (keyword counted as token 0)
    TOKENS: ClassVar[dict[str, int]] = {}
    KEYWORD: ClassVar[str] = ""

    path: str
    values: np.ndarray
    offsets: np.ndarray
    start: int = 0   # byte offset of the block's opening keyword or brace
    end: int = 0     # byte offset just after the block

    @field_validator("values")
    @classmethod
    def _check_values(cls, v: np.ndarray) -> np.ndarray:
        if not isinstance(v, np.ndarray) or v.dtype != np.float64 or v.ndim != 2:
            raise ValueError("values must be a 2-D float64 array")
        if v.shape[1] != len(cls.FIELDS):
            raise ValueError(f"values must have {len(cls.FIELDS)} columns, not {v.shape[1]}")
        return v

    @field_validator("offsets")
    @classmethod
    def _check_offsets(cls, v: np.ndarray) -> np.ndarray:
        if not isinstance(v, np.ndarray) or v.dtype != np.int64 or v.ndim != 1:
            raise ValueError("offsets must be a 1-D int64 array")
        return v

    @model_validator(mode="after")
    def _check_rows(self):
        if self.values.shape[0] != self.offsets.shape[0]:
            raise ValueError("values and offsets must have one row per record")
        return self

    def __len__(self) -> int:
        return int(self.values.shape[0])

    def col(self, field: str) -> np.ndarray:
        return self.values[:, self.FIELDS.index(field)]

    def cols(self, *fields: str) -> np.ndarray:
        idx = [self.FIELDS.index(f) for f in fields]
        return self.values[:, idx]

    def ints(self, field: str) -> np.ndarray:
        v = self.col(field)
        with np.errstate(invalid="ignore"):
            return np.trunc(np.clip(np.nan_to_num(v), -2**62, 2**62)).astype(np.int64)

    def row_path(self, row: int, field: str | None = None) -> str:
        return f"{self.path}[{row}]" + (f".{field}" if field else "")


def _tokens(layout: str) -> dict[str, int]:
    """'name parent ( x y z )' -> {name: 0, parent: 1, x: 3, ...}; '(' and ')' are skipped names."""
    out = {}
    for i, t in enumerate(layout.split()):
        if t not in ("(", ")", "{", "}") and not t.startswith("kw:"):
            out[t] = i
    return out


class JointBlock(RowBlock):
    """md5mesh ``joints { name parent ( x y z ) ( qx qy qz ) }`` (object space)."""

    FIELDS = ("parent", "x", "y", "z", "qx", "qy", "qz")
    INT_FIELDS = ("parent",)
    TOKENS = _tokens("name parent ( x y z ) ( qx qy qz )")
    names: list[str]


class VertBlock(RowBlock):
    """``vert index ( s t ) startWeight countWeight``."""

    KEYWORD = "vert"
    FIELDS = ("index", "s", "t", "start", "count")
    INT_FIELDS = ("index", "start", "count")
    TOKENS = _tokens("kw:vert index ( s t ) start count")


class TriBlock(RowBlock):
    """``tri index v0 v1 v2``."""

    KEYWORD = "tri"
    FIELDS = ("index", "v0", "v1", "v2")
    INT_FIELDS = FIELDS
    TOKENS = _tokens("kw:tri index v0 v1 v2")


class WeightBlock(RowBlock):
    """``weight index joint bias ( x y z )`` (offset in the joint's bind-pose frame)."""

    KEYWORD = "weight"
    FIELDS = ("index", "joint", "bias", "x", "y", "z")
    INT_FIELDS = ("index", "joint")
    TOKENS = _tokens("kw:weight index joint bias ( x y z )")


class HierarchyBlock(RowBlock):
    """md5anim ``hierarchy { name parent flags startIndex }``."""

    FIELDS = ("parent", "flags", "start")
    INT_FIELDS = FIELDS
    TOKENS = _tokens("name parent flags start")
    names: list[str]


class BoundsBlock(RowBlock):
    """md5anim ``bounds { ( minx miny minz ) ( maxx maxy maxz ) }`` (model space, per frame)."""

    FIELDS = ("minx", "miny", "minz", "maxx", "maxy", "maxz")
    TOKENS = _tokens("( minx miny minz ) ( maxx maxy maxz )")


class BaseframeBlock(RowBlock):
    """md5anim ``baseframe { ( x y z ) ( qx qy qz ) }`` (parent-relative)."""

    FIELDS = ("x", "y", "z", "qx", "qy", "qz")
    TOKENS = _tokens("( x y z ) ( qx qy qz )")


class CameraBlock(RowBlock):
    """md5camera ``camera { ( x y z ) ( qx qy qz ) fov }``."""

    FIELDS = ("x", "y", "z", "qx", "qy", "qz", "fov")
    TOKENS = _tokens("( x y z ) ( qx qy qz ) fov")


class FrameBlock(BaseModel):
    """All ``frame N { values }`` blocks of an md5anim, as CSR arrays.

    ``numbers[f]`` is the number written after ``frame``; frame f's values are
    ``values[starts[f]:starts[f+1]]``; ``offsets[f]`` is the byte offset of its ``frame`` keyword,
    and ``value_offsets`` (optional, filled only by the slow path or on demand) locates values.
    """

    model_config = ConfigDict(arbitrary_types_allowed=True, frozen=True)

    path: str = "frames"
    numbers: np.ndarray
    numbers_float: np.ndarray
    offsets: np.ndarray
    starts: np.ndarray
    values: np.ndarray
    brace_offsets: np.ndarray   # byte offset of each frame's '{'

    @model_validator(mode="after")
    def _check(self):
        n = self.numbers.shape[0]
        if self.starts.shape != (n + 1,) or self.offsets.shape != (n,):
            raise ValueError("frames: starts must have n+1 entries and offsets n")
        if self.values.dtype != np.float64 or self.values.ndim != 1:
            raise ValueError("frames: values must be a 1-D float64 array")
        return self

    def __len__(self) -> int:
        return int(self.numbers.shape[0])

    @property
    def counts(self) -> np.ndarray:
        return np.diff(self.starts)

    def matrix(self, width: int) -> np.ndarray | None:
        """(frames, width) view when every frame holds exactly ``width`` values."""
        c = self.counts
        if len(self) and (c == width).all():
            return self.values.reshape(len(self), width) if width else np.zeros((len(self), 0))
        return None
