"""Output formats: one module per format, each with ``render(ctx: RenderContext) -> str``.

Modules are imported only when their format is used, so the check path stays light.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

FORMATS: dict[str, str] = {
    "text": "app.formats.text",
    "concise": "app.formats.concise",
    "json": "app.formats.json_report",
    "json-lines": "app.formats.json_lines",
    "sarif": "app.formats.sarif",
    "github": "app.formats.github",
    "junit": "app.formats.junit",
    "gitlab": "app.formats.gitlab",
}
FOLD_THRESHOLD = 10     # text/concise: more than this many findings of one rule in one file fold
FOLD_SAMPLES = 5        # sample locations shown for a folded entry


@dataclass
class RenderContext:
    report: object                              # schemas.report.Report
    source: Callable[[str], bytes | None] = lambda path: None   # file bytes by report path
    statistics: bool = False
    fold_threshold: int = FOLD_THRESHOLD


def source_reader(given: dict[str, bytes]) -> Callable[[str], bytes | None]:
    """File bytes by report path: the given ones (stdin), else read from disk (None if unreadable)."""
    def source(path: str) -> bytes | None:
        if path in given:
            return given[path]
        try:
            with open(path, "rb") as fh:
                return fh.read()
        except OSError:
            return None
    return source


def write_files(report, outputs: list[tuple[str, str]], source) -> None:
    """``--output FORMAT:PATH``: render each format into its file (OSError when it cannot be written)."""
    from pathlib import Path
    for fmt, path in outputs:
        text = render(fmt, RenderContext(report=report, source=source))
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)


def render(fmt: str, ctx: RenderContext) -> str:
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; choose from {', '.join(FORMATS)}")
    if ctx.statistics and fmt in ("text", "concise", "json"):
        from app.formats import statistics
        return statistics.render(ctx, as_json=fmt == "json")
    return importlib.import_module(FORMATS[fmt]).render(ctx)


def plural(n: int, word: str) -> str:
    return f"{n:,} {word}" if n == 1 else f"{n:,} {word}s"


def pairing_lines(report) -> list[str]:
    """One line per md5anim: which mesh it was checked against and how, so no pairing is silent."""
    out = []
    for f in report.files:
        if f.kind != "md5anim":
            continue
        if f.paired_mesh:
            out.append(f"{f.path}: checked against {f.paired_mesh} ({f.pairing})")
        else:
            out.append(f"{f.path}: not checked against a mesh (none found; use --mesh or a .def)")
    return out


def summary_line(report) -> str:
    s = report.summary
    nfiles = s.files
    bad = sum(1 for f in report.files if f.diagnostics)
    suppressed = sum(getattr(f, "suppressed", 0) for f in report.files)
    omitted = sum(sum(getattr(f, "omitted", {}).values()) for f in report.files)
    tail = []
    if suppressed:
        tail.append(f"{suppressed:,} suppressed")
    if omitted:
        tail.append(f"{omitted:,} of them not listed (capped)")
    extra = f" ({'; '.join(tail)})" if tail else ""
    if not (s.errors or s.warnings or s.infos):
        return f"All checks passed: {plural(nfiles, 'file')}, no findings{extra}."
    return (f"Found {plural(s.errors, 'error')}, {plural(s.warnings, 'warning')} and "
            f"{plural(s.infos, 'info')} in {bad:,} of {plural(nfiles, 'file')}{extra}.")


def fold(diagnostics, threshold: int = FOLD_THRESHOLD):
    """Yield (diagnostic, others) in order; a rule with more than ``threshold`` findings in the
    file yields its first diagnostic once with the list of the others, and skips those."""
    counts: dict[str, int] = {}
    for d in diagnostics:
        counts[d.code] = counts.get(d.code, 0) + 1
    folded: dict[str, list] = {}
    for d in diagnostics:
        if counts[d.code] > threshold:
            folded.setdefault(d.code, []).append(d)
    seen: set[str] = set()
    for d in diagnostics:
        if d.code in folded:
            if d.code in seen:
                continue
            seen.add(d.code)
            yield d, folded[d.code][1:]
        else:
            yield d, []


def headline(path: str, d) -> str:
    return f"{path}:{d.line}:{d.column}: {d.code} {d.severity}: {d.message} [{d.rule}]"


def fold_note(d, others) -> str:
    samples = ", ".join(f"{o.line}:{o.column}" for o in others[:FOLD_SAMPLES])
    more = "" if len(others) <= FOLD_SAMPLES else ", ..."
    return (f"{len(others) + 1:,} {d.code} {d.rule} findings in this file; this is the first, "
            f"others at {samples}{more} (every one is in --format json)")
