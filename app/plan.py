"""The Plan: everything that decides a file's report except the file itself.

One Plan per configuration: the resolved rule configuration, the per-file-ignores (and the folder
their globs are relative to), the per-file cap, whether inline suppressions apply, the fail-on
level, whether pairing may read the disk (and how: the configured pairs, the mesh-side bounds
check), and the baseline. It is frozen and picklable, so the CLI,
its ``--jobs`` workers and the REST worker all run the same check pipeline (app/pipeline.py) with
it. ``Config.plan()`` (app/config.py) builds one from a configuration layer; the REST service
builds one from its query parameters.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass
from pathlib import Path

from app.baseline import Baseline
from rules.engine import ResolvedConfig


@dataclass(frozen=True)
class Plan:
    rc: ResolvedConfig
    fail_on: str = "error"
    cap: int = 0                       # diagnostics listed per file (0: only pipeline.listed_cap); errors first
    inline_suppressions: bool = True
    per_file_ignores: tuple[tuple[str, tuple[str, ...]], ...] = ()
    root: str = ""                     # the folder per-file-ignores globs are relative to
    disk: bool = False                 # pairing may read the disk (CLI) or not (REST)
    baseline: Baseline | None = None
    # [tool.md5lint.pairs]: (mesh path or glob, (anim globs, ...)), relative to root (app/pairing.py)
    pairs: tuple[tuple[str, tuple[str, ...]], ...] = ()
    disk_bounds: bool = False          # read anims on disk whole for the mesh-side bounds check (MD606)

    def ignored_for(self, file_path: str) -> tuple[str, ...]:
        """Selectors that per-file-ignores disable for one file (matched relative to root)."""
        if not self.per_file_ignores:
            return ()
        rel = relative(file_path, Path(self.root or "."))
        base = rel.rsplit("/", 1)[-1]
        out: list[str] = []
        for pattern, sels in self.per_file_ignores:
            pat = pattern[2:] if pattern.startswith("./") else pattern
            target = rel if "/" in pat else base
            if fnmatch.fnmatchcase(target, pat) or fnmatch.fnmatchcase(rel, pat):
                out.extend(sels)
        return tuple(out)


def relative(file_path: str, root: Path) -> str:
    """``file_path`` relative to ``root`` (posix), or as given when it is not under it."""
    p = Path(file_path)
    try:
        p = p.resolve().relative_to(root.resolve())
    except (ValueError, OSError):
        pass
    return p.as_posix()
