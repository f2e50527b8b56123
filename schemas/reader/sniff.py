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
    if _CAMERA.search(head):
        return "md5camera"
    if _ANIM.search(head):
        return "md5anim"
    if _MESH.search(head):
        return "md5mesh"
    return "unknown"
