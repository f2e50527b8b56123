"""What the check pipeline may read from the disk besides its inputs (CLI only; never the REST
service): .def files near the inputs, and the meshes and anims they or the pairing heuristics name.
Each file is read at most once per run (``Disk`` caches the documents it reads).
"""
from __future__ import annotations

import glob
import os

MAX_DEF_FILES = 64
MAX_DEF_BYTES = 8 << 20
MAX_ANCESTORS = 6


def ancestors(path: str, levels: int = MAX_ANCESTORS) -> list[str]:
    """The folder of ``path`` and up to ``levels`` folders above it."""
    d = os.path.dirname(os.path.abspath(path))
    out = []
    for _ in range(levels + 1):
        out.append(d)
        parent = os.path.dirname(d)
        if parent == d:
            break
        d = parent
    return out


def find_ci(base: str, rel: str) -> str | None:
    """``base/rel`` on disk, matching each component case-insensitively (as the engine's file
    system lookups do)."""
    cur = base
    for part in [p for p in rel.replace("\\", "/").split("/") if p and p != "."]:
        cand = os.path.join(cur, part)
        if os.path.exists(cand):
            cur = cand
            continue
        try:
            names = os.listdir(cur)
        except OSError:
            return None
        low = part.lower()
        hit = next((n for n in sorted(names) if n.lower() == low), None)
        if hit is None:
            return None
        cur = os.path.join(cur, hit)
    return cur if os.path.isfile(cur) else None


class Disk:
    """Reads for one run, each file at most once."""

    def __init__(self):
        self._docs: dict[tuple[str, str], object] = {}

    def document(self, path: str, kind: str):
        """The Document of a file on disk (None when it cannot be read)."""
        key = (os.path.realpath(path), kind)
        if key not in self._docs:
            doc = None
            try:
                with open(path, "rb") as fh:
                    data = fh.read()
                from schemas.reader import read
                doc = read(data, kind)
            except OSError:
                doc = None
            self._docs[key] = doc
        return self._docs[key]

    def defs_near(self, paths: list[str], known: set[str]) -> list[tuple[str, object]]:
        """(path, DefDocument) of the ``*.def`` files in the folders of ``paths``, their ancestors
        and the ancestors' ``def/`` folders (at most MAX_DEF_FILES, each at most MAX_DEF_BYTES)."""
        dirs: list[str] = []
        for p in paths:
            for d in ancestors(p):
                if d not in dirs:
                    dirs.append(d)
        seen = set(known)
        found: list[tuple[str, object]] = []
        for d in dirs:
            for pattern in (os.path.join(d, "*.def"), os.path.join(d, "def", "*.def")):
                for p in sorted(glob.glob(pattern)):
                    rp = os.path.realpath(p)
                    if rp in seen:
                        continue
                    seen.add(rp)
                    if len(found) >= MAX_DEF_FILES:
                        return found
                    doc = self._def(p)
                    if doc is not None:
                        found.append((p, doc))
        return found

    def _def(self, path: str):
        try:
            if os.path.getsize(path) > MAX_DEF_BYTES:
                return None
            return self.document(path, "def")
        except OSError:
            return None
