"""Baseline files: accept today's findings, report only new ones.

``--write-baseline FILE`` records every current finding as an entry keyed by
(file path relative to the baseline's folder, rule name, structural path) with a count; lines
and columns are never stored, so a re-export that shifts lines keeps the baseline valid.
``--baseline FILE`` then drops up to ``count`` findings per key and reports the rest.

File format (JSON, sorted, stable for diffs)::

    {"md5lint-baseline": 1,
     "entries": [{"file": "models/imp.md5mesh", "rule": "weight-sum-not-one",
                  "path": "meshes[0].verts[12]", "count": 1}, ...]}
"""
from __future__ import annotations

import json
import os
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

FORMAT_KEY = "md5lint-baseline"
VERSION = 1


class BaselineError(ValueError):
    pass


def _rel(file_path: str, root: Path) -> str:
    if file_path in ("-", ""):
        return file_path
    p = Path(file_path).absolute()
    try:
        return Path(os.path.relpath(p, root)).as_posix()
    except ValueError:   # another drive on Windows
        return p.as_posix()


def write(path: Path, file_reports) -> int:
    root = path.absolute().parent
    counts: Counter = Counter()
    for fr in file_reports:
        rel = _rel(fr.path, root)
        for d in fr.diagnostics:
            counts[(rel, d.rule, d.path)] += 1
    entries = [{"file": f, "rule": r, "path": p, "count": n} for (f, r, p), n in sorted(counts.items())]
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({FORMAT_KEY: VERSION, "entries": entries}, indent=1) + "\n",
                        encoding="utf-8")
    except OSError as e:
        raise BaselineError(f"cannot write baseline {path}: {e}") from None
    return sum(counts.values())


@dataclass(frozen=True)
class Baseline:
    """The recorded findings, per file: {relative file: {(rule, path): count}} (frozen, picklable)."""

    root: Path
    entries: dict[str, dict[tuple[str, str], int]] = field(default_factory=dict)

    @classmethod
    def load(cls, path: Path) -> "Baseline":
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise BaselineError(f"baseline file not found: {path}") from None
        except (OSError, ValueError) as e:
            raise BaselineError(f"cannot read baseline {path}: {e}") from None
        if not isinstance(data, dict) or data.get(FORMAT_KEY) != VERSION or \
                not isinstance(data.get("entries"), list):
            raise BaselineError(f"{path}: not an md5lint baseline (version {VERSION})")
        entries: dict[str, dict[tuple[str, str], int]] = {}
        for e in data["entries"]:
            try:
                per_file = entries.setdefault(str(e["file"]), {})
                key = (str(e["rule"]), str(e["path"]))
                per_file[key] = per_file.get(key, 0) + int(e.get("count", 1))
            except (KeyError, TypeError, ValueError):
                raise BaselineError(f"{path}: malformed entry {e!r}") from None
        return cls(path.absolute().parent, entries)

    def filter(self, file_path: str, diagnostics: list) -> tuple[list, int]:
        """(the diagnostics not recorded for this file, how many were dropped)."""
        remaining = dict(self.entries.get(_rel(file_path, self.root), {}))
        if not remaining:
            return diagnostics, 0
        kept = []
        for d in diagnostics:
            key = (d.rule, d.path)
            if remaining.get(key, 0) > 0:
                remaining[key] -= 1
            else:
                kept.append(d)
        return kept, len(diagnostics) - len(kept)
