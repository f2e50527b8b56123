"""Reading uploads: client file names are display labels only, never paths."""
from __future__ import annotations

import re
import unicodedata

MAX_NAME = 200
_BAD = re.compile(r"[\x00-\x1f\x7f]")

KIND_ALIASES = {"md5mesh": "md5mesh", "mesh": "md5mesh", "md5anim": "md5anim", "anim": "md5anim",
                "md5camera": "md5camera", "camera": "md5camera", "def": "def"}


def sanitise_name(name: str | None, default: str = "upload") -> str:
    """A safe display label from a client-supplied file name.

    Keeps only the last path component (``/`` and ``\\`` both separate), drops control
    characters, refuses ``.``/``..``, and limits the length while keeping the extension. The
    result is put in the report; it is never used to open, create or look up anything.
    """
    if not name:
        return default
    name = unicodedata.normalize("NFC", str(name))
    name = name.replace("\\", "/").rsplit("/", 1)[-1]
    name = _BAD.sub("", name).strip()
    if name in ("", ".", ".."):
        return default
    if len(name) > MAX_NAME:
        stem, dot, ext = name.rpartition(".")
        if dot and 0 < len(ext) <= 16:
            name = stem[: MAX_NAME - len(ext) - 1] + "." + ext
        else:
            name = name[:MAX_NAME]
    return name
