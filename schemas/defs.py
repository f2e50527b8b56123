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
            continue
        if t.kind not in (NAME, STR):
            continue
        key = t.text
        if key == "mesh":
            p = lx.next()
            if p.kind in (NAME, STR):
                m["mesh"] = DefRef(path=p.text, start=p.start, end=p.end)
        elif key == "inherit":
            p = lx.next()
            if p.kind in (NAME, STR):
                m["inherit"] = p.text
        elif key == "anim":
            alias = lx.next()
            if alias.kind not in (NAME, STR, NUM):
                continue
            paths = []
            while True:
                p = lx.next()
                if p.kind in (NAME, STR):
                    paths.append(DefRef(path=p.text, start=p.start, end=p.end))
                if lx.peek().kind == PUNCT and lx.peek().text == ",":
                    lx.next()
                    continue
                break
            m["anims"].append(AnimRef(alias=alias.text, offset=t.start, paths=paths))
            if lx.peek().kind == PUNCT and lx.peek().text == "{":
                lx.next()
                _skip_block(lx)
        elif key in ("channel", "offset"):
            # channel <name> ( joints ) / offset ( x y z ): skip the parenthesised list
            if key == "channel":
                lx.next()
            if lx.peek().kind == PUNCT and lx.peek().text == "(":
                while True:
                    p = lx.next()
                    if p.kind == EOF or (p.kind == PUNCT and p.text == ")"):
                        break
