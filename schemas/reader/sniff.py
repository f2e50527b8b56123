"""Decide which kind a file is: md5mesh, md5anim, md5camera, def or unknown.

``kind_of`` is the one place this is decided (the CLI, the pipeline, grouping and the REST service
all call it): a forced kind wins, then the file name's extension, then the content's keywords.
"""
from __future__ import annotations

import re

EXTENSIONS = {".md5mesh": "md5mesh", ".md5anim": "md5anim", ".md5camera": "md5camera", ".def": "def"}

_MESH = re.compile(rb"\b(numMeshes|joints|numbones|nummeshes)\b")
_ANIM = re.compile(rb"\b(numAnimatedComponents|hierarchy|baseframe|numchannels)\b")
_CAMERA = re.compile(rb"\b(numCuts|cuts)\b")


def kind_from_name(name: str | None) -> str | None:
    if not name:
        return None
    low = name.lower()
    for ext, kind in EXTENSIONS.items():
        if low.endswith(ext):
            return kind
    return None


def sniff_kind(data: bytes) -> str:
    head = data[:65536]
    for kind, pattern, words in (("md5camera", _CAMERA, (b"numCuts", b"cuts")),
                                 ("md5anim", _ANIM, (b"numAnimatedComponents", b"hierarchy", b"baseframe",
                                                     b"numchannels")),
                                 ("md5mesh", _MESH, (b"numMeshes", b"joints", b"numbones", b"nummeshes"))):
        # a cheap substring test first; the word-boundary regex only where a keyword may be
        if any(w in head for w in words) and pattern.search(head):
            return kind
    return "unknown"


def kind_of(name: str | None, data: bytes | None = None, forced: str | None = None) -> str:
    """The kind of a file: ``forced`` if given, else by extension, else sniffed from ``data``
    (its first 64 KB are enough), else "unknown"."""
    if forced:
        return forced
    by_name = kind_from_name(name)
    if by_name is not None:
        return by_name
    return sniff_kind(data) if data else "unknown"
