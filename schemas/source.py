"""Source text bookkeeping: byte offsets to 1-based line/column spans, computed lazily.

Row blocks keep only the byte offset of each record; a diagnostic turns an offset into a
line and column here, so no Python object per row is ever made.
"""
from __future__ import annotations

from functools import cached_property

import numpy as np
from pydantic import BaseModel, ConfigDict


class Span(BaseModel):
    model_config = ConfigDict(frozen=True)

    line: int
    column: int
    end_line: int
    end_column: int


class SourceMap:
    """Maps byte offsets of one file's bytes to lines and columns.

    Lines end at LF, CRLF or a lone CR. Columns count bytes, 1-based.
    """

    def __init__(self, data: bytes):
        self.data = data
        self._lookups = 0
        self._lf_only: bool | None = None

    @cached_property
    def line_starts(self) -> np.ndarray:
        buf = np.frombuffer(self.data, dtype=np.uint8)
        lf = np.flatnonzero(buf == 10)
        cr = np.flatnonzero(buf == 13)
        if cr.size:
            # a CR that is not followed by LF ends a line too
            nxt = cr + 1
            lone = cr[(nxt >= buf.size) | (buf[np.minimum(nxt, buf.size - 1)] != 10)]
            ends = np.union1d(lf, lone) if lone.size else lf
        else:
            ends = lf
        return np.concatenate(([0], ends + 1)).astype(np.int64)

    def line_col(self, offset: int) -> tuple[int, int]:
        # a few lookups in a big LF/CRLF file: count newlines instead of indexing every line
        if "line_starts" not in self.__dict__ and self._lookups < 64 and self._lf_ok():
            self._lookups += 1
            offset = max(0, min(int(offset), len(self.data)))
            line = self.data.count(b"\n", 0, offset) + 1
            return line, offset - (self.data.rfind(b"\n", 0, offset) + 1) + 1
        starts = self.line_starts
        i = int(np.searchsorted(starts, offset, side="right")) - 1
        return i + 1, int(offset - starts[i]) + 1

    def _lf_ok(self) -> bool:
        """True when every line ends in LF (a CR, if any, is always part of CRLF)."""
        if self._lf_only is None:
            d = self.data
            self._lf_only = b"\r" not in d or d.count(b"\r") == d.count(b"\r\n")
        return self._lf_only

    def span(self, start: int, end: int | None = None) -> Span:
        """Span of bytes [start, end). An empty or missing end gives a one-character span."""
        start = max(0, min(int(start), len(self.data)))
        if end is None or end <= start:
            end = start + 1
        line, col = self.line_col(start)
        eline, ecol = self.line_col(max(start, int(end) - 1))
        return Span(line=line, column=col, end_line=eline, end_column=ecol + 1)

    def token(self, offset: int, k: int) -> tuple[int, int]:
        """Byte span of the k-th token of the record at ``offset`` (schemas.lexer.locate_token),
        with the records' tokens kept between calls."""
        loc = self.__dict__.get("_locator")
        if loc is None:
            from schemas.lexer import TokenLocator
            loc = self._locator = TokenLocator(self.data)
        return loc.locate(offset, k)

    def line_bytes(self, line: int) -> bytes | None:
        """The bytes of a 1-based line, without its line ending (for excerpts); None past the end."""
        starts = self.line_starts
        if line < 1 or line > starts.size:
            return None
        a = int(starts[line - 1])
        b = int(starts[line]) if line < starts.size else len(self.data)
        return self.data[a:b].rstrip(b"\r\n")
