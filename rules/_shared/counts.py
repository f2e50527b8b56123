"""Declared count versus records present: one shared check for every *-count-mismatch rule.

Too few records is reported at the declared count (the value that disagrees with the file);
too many at the first record past the count (where the engine fails, or stops reading).
"""
from __future__ import annotations

from typing import Callable, Iterator

import numpy as np

from rules._shared.fixes import integer, replace_scalar
from rules._shared.header import declared
from rules.base import Finding, Fix
from schemas.blocks import Scalar


def count_mismatch(count: Scalar | None, count_path: str, offsets: np.ndarray, holder: str,
                   noun: tuple[str, str], path_of: Callable[[int], str], *,
                   extra_severity: str | None = None, extra_note: str = "",
                   minimum: int = 0, fixable: bool = True, complete: bool = True) -> Iterator[Finding]:
    """Findings for a declared ``count`` against the records at ``offsets``.

    ``holder`` names where the records are ("the joints block", "mesh 0"), ``noun`` the record in
    singular and plural, ``path_of(i)`` the path of record i. ``extra_severity`` downgrades
    "too many" where the engine ignores the extras. A count below ``minimum`` is left to
    header-value-out-of-range (the engine refuses it before reading any record). ``fixable``: the
    count can be set to the records present (False when another block shares the count and does not
    agree). ``complete``: False when the file ends inside the block, so that missing records are
    the reader's unexpected-eof, not a count mismatch as well.
    """
    n = declared(count)
    present = int(len(offsets))
    if n is None or n < minimum or n == present or (present < n and not complete):
        return
    name = count_path.rsplit(".", 1)[-1]
    has = f"{holder} has {present} {noun[0] if present == 1 else noun[1]}"
    # the engine refused the file; with the count set to the records present it reads them all. Where
    # extras are ignored (extra_severity), raising the count makes the engine read more: unsafe
    fix = Fix(f"Set {name} to {present}", safe=present < n or extra_severity is None,
              edits=(replace_scalar(count, integer(present)),)) if fixable and present >= minimum else None
    if present < n:
        yield Finding(f"{name} is {n} but {has} ({n - present} missing)",
                      start=count.offset, end=count.end, path=count_path, fix=fix)
    else:
        yield Finding(f"{name} is {n} but {has} ({present - n} extra, from {noun[0]} {n} on){extra_note}",
                      start=int(offsets[n]), token=0, path=path_of(n),
                      severity=extra_severity, fix=fix)
