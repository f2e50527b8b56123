"""Doom 3 ``.def`` files: the ``model`` declarations that bind md5anims to an md5mesh
(docs/engine.md §6.3).

Only what pairing and the .def rules need is read: every top-level decl is skipped by brace
matching, and inside ``model <name> { ... }`` the ``mesh <path>`` and ``anim <alias> <path>[, <path>]``
keys (with an optional ``{ ... }`` of frame commands after an anim). Decl lexing never stops the
game (LEXFL_NOFATALERRORS), so this reader reports nothing itself.
"""
from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from schemas.document import Document
from schemas.lexer import EOF, NAME, NUM, PUNCT, STR, Lexer
from schemas.source import SourceMap


class DefRef(BaseModel):
    """A file path written in a decl (where it resolves is decided by pairing, app/pairing.py)."""

    model_config = ConfigDict(frozen=True)

    path: str
    start: int
    end: int


class AnimRef(BaseModel):
    model_config = ConfigDict(frozen=True)

    alias: str
    offset: int
    paths: list[DefRef] = Field(default_factory=list)


class ModelDecl(BaseModel):
    model_config = ConfigDict(frozen=True)

    name: str
    offset: int
    mesh: DefRef | None = None
    inherit: str | None = None
    anims: list[AnimRef] = Field(default_factory=list)


class DefDocument(Document):
    kind: Literal["def"] = "def"  # type: ignore[assignment]
    models: list[ModelDecl] = Field(default_factory=list)


def normalise(path: str) -> str:
    """A decl or file path as the engine compares them: '\\' -> '/', lowercase."""
    return path.replace("\\", "/").lower()


def read_def(data: bytes, source: SourceMap | None = None) -> DefDocument:
    lx = Lexer(data, concat_strings=True, record=False)
    models: list[ModelDecl] = []
    while True:
        t = lx.next()
        if t.kind == EOF:
            break
        if t.kind in (NAME, STR) and t.text == "model":
            name = lx.next()
            if name.kind == EOF:
                break
            brace = lx.next()
            if brace.kind == PUNCT and brace.text == "{":
                models.append(_model(lx, name.text, t.start))
            continue
        if t.kind == PUNCT and t.text == "{":
            _skip_block(lx)
    return DefDocument(source=source or SourceMap(data), models=models, complete=True)


def _skip_block(lx: Lexer) -> None:
    depth = 1
    while depth:
        t = lx.next()
        if t.kind == EOF:
            return
        if t.kind == PUNCT and t.text == "{":
            depth += 1
        elif t.kind == PUNCT and t.text == "}":
            depth -= 1


def _model(lx: Lexer, name: str, offset: int) -> ModelDecl:
    m: dict = {"name": name, "offset": offset, "anims": []}
    while True:
        t = lx.next()
        if t.kind == EOF or (t.kind == PUNCT and t.text == "}"):
            return ModelDecl(**m)
        if t.kind == PUNCT and t.text == "{":
            _skip_block(lx)
        elif t.kind in (NAME, STR) and t.text in _KEYS:
            _KEYS[t.text](lx, t, m)


def _path_key(field: str):
    def read(lx: Lexer, t, m: dict) -> None:
        p = lx.next()
        if p.kind in (NAME, STR):
            m[field] = DefRef(path=p.text, start=p.start, end=p.end) if field == "mesh" else p.text
    return read


def _anim(lx: Lexer, t, m: dict) -> None:
    """``anim <alias> <path>[, <path> ...] [{ frame commands }]``."""
    alias = lx.next()
    if alias.kind not in (NAME, STR, NUM):
        return
    paths = []
    while True:
        p = lx.next()
        if p.kind in (NAME, STR):
            paths.append(DefRef(path=p.text, start=p.start, end=p.end))
        if not _next_is(lx, ","):
            break
        lx.next()
    m["anims"].append(AnimRef(alias=alias.text, offset=t.start, paths=paths))
    if _next_is(lx, "{"):
        lx.next()
        _skip_block(lx)


def _skip_list(lx: Lexer, t, m: dict) -> None:
    """``channel <name> ( joints )`` / ``offset ( x y z )``: skip the parenthesised list."""
    if t.text == "channel":
        lx.next()
    if not _next_is(lx, "("):
        return
    while True:
        p = lx.next()
        if p.kind == EOF or (p.kind == PUNCT and p.text == ")"):
            return


def _next_is(lx: Lexer, punct: str) -> bool:
    nxt = lx.peek()
    return nxt.kind == PUNCT and nxt.text == punct


_KEYS = {"mesh": _path_key("mesh"), "inherit": _path_key("inherit"), "anim": _anim,
         "channel": _skip_list, "offset": _skip_list}
