"""Output formats: one module per format, each with ``render(ctx: RenderContext) -> str``.

Modules are imported only when their format is used, so the check path stays light.

Any file name must survive every format: paths are ``str`` from ``os.fsdecode`` (a byte that is
not UTF-8 is a lone surrogate), so ``clean`` shows such a byte as ``\\xNN`` and every format's text
is valid UTF-8 (``render`` cleans the whole output; the JSON formats clean their values before
encoding, SARIF URIs percent-encode the name's real bytes).

Colour (text and concise only): ``use_color`` decides, ruff-like: ``--color never``/``always`` win; else
``NO_COLOR`` (any non-empty value) turns it off, ``FORCE_COLOR`` (any non-empty value) on, and otherwise
it is on when stdout is a terminal (and ``TERM`` is not ``dumb``). ``RenderContext.color`` is False by
default, so files written with ``--output`` never get escape codes.

Fixes: a diagnostic whose ``fix`` ``--fix`` would apply (safe ones; unsafe ones too with
``unsafe_fixes``) gets ``[*]`` after its code, and the summary line counts them.
"""
from __future__ import annotations

import importlib
import os
from dataclasses import dataclass, field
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
# never folded: each of these names another file (an anim on disk), which a fold would hide
NO_FOLD = frozenset({"MD605", "MD606"})


@dataclass
class RenderContext:
    report: object                              # schemas.report.Report
    source: Callable[[str], bytes | None] = lambda path: None   # file bytes by report path
    statistics: bool = False
    fold_threshold: int = FOLD_THRESHOLD
    skipped: list = field(default_factory=list)   # app.inputs.Skipped: files a folder walk did not open
    color: bool = False                         # ANSI colour (text, concise): see use_color
    unsafe_fixes: bool = False                  # --unsafe-fixes: unsafe fixes count as fixable ([*])

    @property
    def style(self) -> "Style":
        return Style(self.color)


COLOR_CHOICES = ("auto", "always", "never")


def use_color(mode: str = "auto", stream=None, environ=None) -> bool:
    """Whether console output gets ANSI colour: ``mode`` always/never wins; for auto, a non-empty
    NO_COLOR turns it off, a non-empty FORCE_COLOR on (NO_COLOR wins over FORCE_COLOR), else it
    is on when ``stream`` is a terminal and TERM is not ``dumb``."""
    if mode == "never":
        return False
    if mode == "always":
        return True
    env = os.environ if environ is None else environ
    if env.get("NO_COLOR"):
        return False
    if env.get("FORCE_COLOR"):
        return True
    if env.get("TERM") == "dumb":
        return False
    try:
        return bool(stream is not None and stream.isatty())
    except (AttributeError, ValueError, OSError):   # closed or not a file
        return False


SEVERITY_COLOR = {"error": "1;31", "warning": "1;33", "info": "1;34"}


class Style:
    """ANSI SGR styling, or none (every method returns its text unchanged when ``on`` is False)."""

    def __init__(self, on: bool):
        self.on = on

    def _sgr(self, codes: str, text: str) -> str:
        return f"\x1b[{codes}m{text}\x1b[0m" if self.on and text else text

    def bold(self, text: str) -> str:
        return self._sgr("1", text)

    def dim(self, text: str) -> str:
        return self._sgr("2", text)

    def severity(self, level: str, text: str | None = None) -> str:
        return self._sgr(SEVERITY_COLOR.get(level, "1"), level if text is None else text)

    def fix(self, text: str) -> str:
        return self._sgr("36", text)

    def gutter(self, text: str) -> str:
        return self._sgr("1;34", text)

    def label(self, text: str) -> str:
        return self._sgr("1;36", text)


TEXT_NOTES = ("text", "concise", "github")
UNREADABLE = "MD903"   # formats that list skipped files above their summary


def clean(s: str) -> str:
    """``s`` as valid UTF-8 text: a lone surrogate from ``os.fsdecode`` (a non-UTF-8 byte of a file
    name) becomes ``\\xNN``; everything else is unchanged."""
    try:
        return s.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
    except UnicodeEncodeError:   # a surrogate surrogateescape did not make: show it as \\uNNNN
        import re
        s = re.sub("[\ud800-\udc7f\udd00-\udfff]", lambda m: f"\\u{ord(m.group()):04x}", s)
        return s.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


def clean_tree(obj):
    """``clean`` on every string of a JSON-like value."""
    if isinstance(obj, str):
        return clean(obj)
    if isinstance(obj, dict):
        return {clean_tree(k): clean_tree(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [clean_tree(v) for v in obj]
    return obj


def parse_outputs(specs) -> list[tuple[str, str]]:
    """``--output FORMAT:PATH`` values (raises ValueError)."""
    out = []
    for spec in specs:
        fmt, sep, path = spec.partition(":")
        if not sep or not path:
            raise ValueError(f"--output expects FORMAT:PATH, got {spec!r}")
        if fmt not in FORMATS:
            raise ValueError(f"--output: unknown format {fmt!r}; choose from {', '.join(FORMATS)}")
        out.append((fmt, path))
    return out


def source_reader(given: dict[str, bytes]) -> Callable[[str], bytes | None]:
    """File bytes by report path: the given ones (stdin), else read from disk, only from a regular
    file (app.disk.read_regular; None when it cannot be read)."""
    def source(path: str) -> bytes | None:
        if path in given:
            return given[path]
        from app.disk import read_regular
        try:
            return read_regular(path)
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
        return clean(statistics.render(ctx, as_json=fmt == "json"))
    return clean(importlib.import_module(FORMATS[fmt]).render(ctx))


def skipped_lines(ctx: RenderContext) -> list[str]:
    """One line per file a folder walk skipped (a special file or a symlink leading outside)."""
    return [f"{s.path}: skipped ({s.reason})" for s in ctx.skipped]


def notes_elsewhere(fmt: str, ctx: RenderContext) -> list[str]:
    """The skipped-file lines a format has no place for (the caller prints them on stderr)."""
    if fmt in TEXT_NOTES and not ctx.statistics:
        return []
    return [clean(line) for line in skipped_lines(ctx)]


def plural(n: int, word: str) -> str:
    return f"{n:,} {word}" if n == 1 else f"{n:,} {word}s"


def pairing_lines(report) -> list[str]:
    """One line per md5anim: which mesh it was checked against and how (and whether that mesh was
    read from the disk rather than checked), so no pairing is silent; one per md5mesh that was
    checked against anims on disk, naming them."""
    out = []
    checked = {f.path for f in report.files}
    for f in report.files:
        if any(d.code == UNREADABLE for d in f.diagnostics):
            continue                 # not read: nothing was paired
        if f.kind == "md5mesh" and f.pairing:
            out.append(f"{f.path}: checked against {f.pairing}")
        if f.kind != "md5anim":
            continue
        if f.paired_mesh:
            disk = "" if f.paired_mesh in checked else ", found on disk"
            out.append(f"{f.path}: checked against {f.paired_mesh} ({f.pairing}{disk})")
        else:
            out.append(f"{f.path}: not checked against a mesh (none found; use --mesh, a .def or "
                       "[tool.md5lint.pairs])")
    return out


def fixable(d, unsafe_fixes: bool = False) -> bool:
    """``--fix`` (with ``unsafe_fixes``: ``--fix --unsafe-fixes``) would repair this diagnostic."""
    fix = getattr(d, "fix", None)
    return fix is not None and (fix.applicability == "safe" or unsafe_fixes)


def fix_counts(report) -> tuple[int, int]:
    """(safe, unsafe) fixes among the listed diagnostics."""
    safe = unsafe = 0
    for f in report.files:
        for d in f.diagnostics:
            fix = getattr(d, "fix", None)
            if fix is None:
                continue
            if fix.applicability == "safe":
                safe += 1
            else:
                unsafe += 1
    return safe, unsafe


def fix_note(report, unsafe_fixes: bool = False, style: "Style | None" = None) -> str:
    """``[*] 3 fixable with --fix (2 more with --unsafe-fixes).`` as ruff says it; "" without fixes."""
    style = style or Style(False)
    safe, unsafe = fix_counts(report)
    if unsafe_fixes:
        safe, unsafe = safe + unsafe, 0
    if safe:
        more = f" ({unsafe:,} more with --unsafe-fixes)" if unsafe else ""
        flag = "--fix --unsafe-fixes" if unsafe_fixes else "--fix"
        return f"{style.fix('[*]')} {safe:,} fixable with {flag}{more}."
    if unsafe:
        return f"{unsafe:,} fixable with --fix --unsafe-fixes."
    return ""


def summary_line(report, unsafe_fixes: bool = False, style: "Style | None" = None) -> str:
    """The closing line: counts, and how many findings ``--fix`` repairs."""
    line = _counts_line(report)
    note = fix_note(report, unsafe_fixes, style)
    return f"{line} {note}" if note else line


def _counts_line(report) -> str:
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
        if counts[d.code] > threshold and d.code not in NO_FOLD:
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


def headline(path: str, d, style: "Style | None" = None, unsafe_fixes: bool = False) -> str:
    """``path:line:col: CODE [*] severity: message [rule]`` (``[*]``: ``--fix`` repairs it)."""
    st = style or Style(False)
    mark = f" {st.fix('[*]')}" if fixable(d, unsafe_fixes) else ""
    return (f"{st.bold(path)}:{d.line}:{d.column}: {st.bold(d.code)}{mark} {st.severity(d.severity)}: "
            f"{d.message} {st.dim('[' + d.rule + ']')}")


def fold_note(d, others) -> str:
    samples = ", ".join(f"{o.line}:{o.column}" for o in others[:FOLD_SAMPLES])
    more = "" if len(others) <= FOLD_SAMPLES else ", ..."
    return (f"{len(others) + 1:,} {d.code} {d.rule} findings in this file; this is the first, "
            f"others at {samples}{more} (every one is in --format json)")
