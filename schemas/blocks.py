"""Columnar row blocks shared by the formats, and the one declaration of each record's layout.

A row block holds every numeric field of its records in one float64 matrix ``values`` of shape
(rows, fields), the byte offset of each record's first token in ``offsets``, and (for joints and
hierarchy) the names. Integer fields are stored as read (float64) so that rules can see a float
where the engine expects an integer; ``ints(field)`` gives them as the engine uses them
(truncated toward zero, as its ParseInt does; see ``engine_ints``).

Each block class declares its record once, as a ``Layout`` (e.g. ``vert index ( s t ) start
count``); the block's columns (``FIELDS``, ``INT_FIELDS``), the token position of every field
(``TOKENS``, for locating a finding without a Python object per row), the token parser's grammar
and the fast path's skeleton and token classes (schemas/reader) are all derived from it.

Arrays are read-only once a block is built.
"""
from __future__ import annotations

from typing import Annotated, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict, PlainSerializer, field_validator, model_validator

# the grammar elements of a record layout
KW, NAME, NUM, OPEN, CLOSE = "kw", "name", "num", "(", ")"
INT_LIMIT = 2 ** 60     # integers are clipped here, so that sums of a few of them never overflow int64


def engine_ints(values: np.ndarray) -> np.ndarray:
    """Integer field values as the engine uses them: truncated toward zero (ParseInt of a float);
    NaN (unreadable) becomes 0, and magnitudes are clipped to INT_LIMIT (the reader has already
    wrapped integers beyond 32 bits the way the engine does and reported them)."""
    if not values.size:
        return np.zeros(values.shape, np.int64)
    with np.errstate(invalid="ignore"):
        clean = np.where(np.isnan(values), 0.0, values)     # +-inf are clipped below
        return np.trunc(np.clip(clean, -INT_LIMIT, INT_LIMIT, out=clean)).astype(np.int64)


class Layout:
    """One record's tokens, e.g. ``Layout("vert index ( s t ) start count", keyword="vert",
    ints=("index", "start", "count"))``: the keyword, ``name`` (a joint name token), ``(``/``)``,
    and every other word a numeric field."""

    def __init__(self, text: str, *, keyword: str | None = None, ints: tuple[str, ...] = ()):
        words = text.split()
        self.text = text
        self.keyword = keyword
        self.grammar: tuple[str, ...] = tuple(
            KW if (i == 0 and w == keyword) else NAME if w == "name" else w if w in (OPEN, CLOSE) else NUM
            for i, w in enumerate(words))
        self.fields: tuple[str, ...] = tuple(w for w, g in zip(words, self.grammar) if g == NUM)
        self.ints = ints
        self.int_positions: tuple[int, ...] = tuple(i for i, f in enumerate(self.fields) if f in ints)
        self.tokens: dict[str, int] = {w: i for i, (w, g) in enumerate(zip(words, self.grammar))
                                       if g in (NUM, NAME)}
        self.named = NAME in self.grammar
        # the fast path's view: the record with each number written as 0 (its skeleton)
        self.skeleton: bytes = " ".join("0" if g == NUM else w for w, g in zip(words, self.grammar)).encode()

    def __repr__(self) -> str:  # pragma: no cover - debugging aid
        return f"Layout({self.text!r})"


def _readonly(v: np.ndarray) -> np.ndarray:
    v.flags.writeable = False
    return v


Array = Annotated[np.ndarray, PlainSerializer(lambda a: a.tolist(), when_used="json")]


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

    LAYOUT: ClassVar[Layout]
    # derived from LAYOUT (see __init_subclass__)
    FIELDS: ClassVar[tuple[str, ...]] = ()
    INT_FIELDS: ClassVar[tuple[str, ...]] = ()
    TOKENS: ClassVar[dict[str, int]] = {}     # token position of each field in its record (keyword = 0)

    path: str
    values: Array
    offsets: Array
    start: int = 0   # byte offset of the block's opening keyword or brace
    end: int = 0     # byte offset just after the block
    complete: bool = True   # False when the file ends (or a comment never closes) before the block does

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        layout = cls.__dict__.get("LAYOUT")
        if layout is not None:
            cls.FIELDS, cls.INT_FIELDS, cls.TOKENS = layout.fields, layout.ints, layout.tokens

    @field_validator("values")
    @classmethod
    def _check_values(cls, v: np.ndarray) -> np.ndarray:
        if not isinstance(v, np.ndarray) or v.dtype != np.float64 or v.ndim != 2:
            raise ValueError("values must be a 2-D float64 array")
        if v.shape[1] != len(cls.FIELDS):
            raise ValueError(f"values must have {len(cls.FIELDS)} columns, not {v.shape[1]}")
        return _readonly(v)

    @field_validator("offsets")
    @classmethod
    def _check_offsets(cls, v: np.ndarray) -> np.ndarray:
        if not isinstance(v, np.ndarray) or v.dtype != np.int64 or v.ndim != 1:
            raise ValueError("offsets must be a 1-D int64 array")
        return _readonly(v)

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
        return engine_ints(self.col(field))

    def row_path(self, row: int, field: str | None = None) -> str:
        return f"{self.path}[{row}]" + (f".{field}" if field else "")


class JointBlock(RowBlock):
    """md5mesh ``joints { name parent ( x y z ) ( qx qy qz ) }`` (object space)."""

    LAYOUT = Layout("name parent ( x y z ) ( qx qy qz )", ints=("parent",))
    names: list[str]


class VertBlock(RowBlock):
    """``vert index ( s t ) startWeight countWeight``."""

    LAYOUT = Layout("vert index ( s t ) start count", keyword="vert", ints=("index", "start", "count"))


class TriBlock(RowBlock):
    """``tri index v0 v1 v2``."""

    LAYOUT = Layout("tri index v0 v1 v2", keyword="tri", ints=("index", "v0", "v1", "v2"))


class WeightBlock(RowBlock):
    """``weight index joint bias ( x y z )`` (offset in the joint's bind-pose frame)."""

    LAYOUT = Layout("weight index joint bias ( x y z )", keyword="weight", ints=("index", "joint"))


class HierarchyBlock(RowBlock):
    """md5anim ``hierarchy { name parent flags startIndex }``."""

    LAYOUT = Layout("name parent flags start", ints=("parent", "flags", "start"))
    names: list[str]


class BoundsBlock(RowBlock):
    """md5anim ``bounds { ( minx miny minz ) ( maxx maxy maxz ) }`` (model space, per frame)."""

    LAYOUT = Layout("( minx miny minz ) ( maxx maxy maxz )")


class BaseframeBlock(RowBlock):
    """md5anim ``baseframe { ( x y z ) ( qx qy qz ) }`` (parent-relative)."""

    LAYOUT = Layout("( x y z ) ( qx qy qz )")


class CameraBlock(RowBlock):
    """md5camera ``camera { ( x y z ) ( qx qy qz ) fov }``."""

    LAYOUT = Layout("( x y z ) ( qx qy qz ) fov")


class FrameBlock(BaseModel):
    """All ``frame N { values }`` blocks of an md5anim, as CSR arrays.

    ``numbers[f]`` is the number written after ``frame`` as the engine reads it (``numbers_float``
    as written); frame f's values are ``values[starts[f]:starts[f+1]]``; ``offsets[f]`` is the byte
    offset of its ``frame`` keyword and ``brace_offsets[f]`` of its ``{``.
    """

    model_config = ConfigDict(arbitrary_types_allowed=True, frozen=True)

    path: str = "frames"
    numbers: Array
    numbers_float: Array
    offsets: Array
    starts: Array
    values: Array
    brace_offsets: Array
    complete: bool = True   # False when the file ends before numFrames frames (or inside the last one)

    @model_validator(mode="after")
    def _check(self):
        n = self.numbers.shape[0]
        if self.starts.shape != (n + 1,) or self.offsets.shape != (n,):
            raise ValueError("frames: starts must have n+1 entries and offsets n")
        if self.values.dtype != np.float64 or self.values.ndim != 1:
            raise ValueError("frames: values must be a 1-D float64 array")
        for a in (self.numbers, self.numbers_float, self.offsets, self.starts, self.values, self.brace_offsets):
            _readonly(a)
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
