"""What ``md5lint check`` writes to the console: its report in the console format (with the
``--output`` files), and stdout written as given (text, or bytes byte-exact) without failing when
the console cannot show a character or the reader went away (``md5lint check | head``).

Stdlib only at import, as app/cli.py; the output formats (app/formats/) are imported when used.
"""
from __future__ import annotations

import os
import sys

from app.errors import UsageError


def console_format(chosen: str | None) -> str:
    """The console format: the one asked for, else workflow annotations inside GitHub Actions
    (as yamllint does), else text."""
    if chosen:
        return chosen
    return "github" if os.environ.get("GITHUB_ACTIONS") == "true" else "text"


def emit(outcome, outputs, *, fmt: str, statistics: bool, color: str, unsafe_fixes: bool,
         err: bool = False) -> None:
    """Write the ``--output`` files, then the report of ``outcome`` (app.check.Outcome) in ``fmt``
    to stdout (``err``: to stderr) and the notices that format has no room for to stderr."""
    from app.formats import RenderContext, notes_elsewhere, render, source_reader, use_color, write_files
    source = source_reader({it.path: it.data for it in outcome.items if it.data is not None})
    try:
        write_files(outcome.report, outputs, source)
    except OSError as e:
        raise UsageError(f"--output: cannot write {e.filename}: {e}") from None
    ctx = RenderContext(report=outcome.report, source=source, statistics=statistics, skipped=outcome.skipped,
                        color=use_color(color, sys.stderr if err else sys.stdout), unsafe_fixes=unsafe_fixes)
    (sys.stderr.write if err else write_stdout)(render(fmt, ctx))
    for line in notes_elsewhere(fmt, ctx):   # formats without room for notices: stderr
        print(line, file=sys.stderr)


def write_stdout(text: str | bytes) -> None:
    try:
        try:
            if isinstance(text, bytes):     # a fixed file or a diff: byte-exact
                sys.stdout.flush()
                sys.stdout.buffer.write(text)
            else:
                sys.stdout.write(text)
        except UnicodeEncodeError:   # a console that cannot show every character
            sys.stdout.buffer.write(text.encode(sys.stdout.encoding or "utf-8", "backslashreplace"))
        sys.stdout.flush()
    except BrokenPipeError:   # `md5lint check | head`
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
