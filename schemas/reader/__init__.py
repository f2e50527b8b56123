"""The tolerant reader: bytes in, a Document (with located ReaderIssues) out. Never raises."""
from __future__ import annotations

from schemas.reader.sniff import kind_from_name, kind_of, sniff_kind
from schemas.reader.read import read

__all__ = ["read", "kind_of", "sniff_kind", "kind_from_name"]
