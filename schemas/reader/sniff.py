"""Decide which MD5 format a file is: by extension, else by its keywords."""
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
