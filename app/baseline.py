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


def keys_of(file_reports, root: Path) -> Counter:
    counts: Counter = Counter()
    for fr in file_reports:
        rel = _rel(fr.path, root)
        for d in fr.diagnostics:
            counts[(rel, d.rule, d.path)] += 1
    return counts


def write(path: Path, file_reports) -> int:
    root = path.absolute().parent
    counts = keys_of(file_reports, root)
    entries = [{"file": f, "rule": r, "path": p, "count": n} for (f, r, p), n in sorted(counts.items())]
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({FORMAT_KEY: VERSION, "entries": entries}, indent=1) + "\n",
                        encoding="utf-8")
    except OSError as e:
        raise BaselineError(f"cannot write baseline {path}: {e}") from None
    return sum(counts.values())


class Baseline:
    def __init__(self, path: Path):
        self.path = path
        self.root = path.absolute().parent
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise BaselineError(f"baseline file not found: {path}") from None
        except (OSError, ValueError) as e:
            raise BaselineError(f"cannot read baseline {path}: {e}") from None
        if not isinstance(data, dict) or data.get(FORMAT_KEY) != VERSION or \
                not isinstance(data.get("entries"), list):
            raise BaselineError(f"{path}: not an md5lint baseline (version {VERSION})")
        self.remaining: Counter = Counter()
        for e in data["entries"]:
            try:
                key = (str(e["file"]), str(e["rule"]), str(e["path"]))
                n = int(e.get("count", 1))
            except (KeyError, TypeError, ValueError):
                raise BaselineError(f"{path}: malformed entry {e!r}") from None
            self.remaining[key] += n

    def filter(self, fr) -> int:
        """Drop the baselined diagnostics of one FileReport in place; returns how many."""
        rel = _rel(fr.path, self.root)
        kept, dropped = [], 0
        for d in fr.diagnostics:
            key = (rel, d.rule, d.path)
            if self.remaining.get(key, 0) > 0:
                self.remaining[key] -= 1
                dropped += 1
            else:
                kept.append(d)
        fr.diagnostics[:] = kept
        return dropped
