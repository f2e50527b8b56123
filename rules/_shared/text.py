"""Message helpers shared by rule modules."""
from __future__ import annotations


def plural(n: int, word: str, many: str | None = None) -> str:
    """'1 vert', '3 verts' (``many`` for irregular plurals)."""
    return f"{n} {word if n == 1 else (many or word + 's')}"
