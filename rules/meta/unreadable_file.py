"""A file or folder md5lint was asked to check but could not or would not read.

What it does
------------
Reports, at line 1 column 1 of the path, why md5lint did not read it: permission denied, a
dangling symlink or a symlink loop, a file that vanished while md5lint ran, an I/O error, a folder
it cannot enter, or (for a path named on the command line) something that is not a regular file:
a FIFO, a socket, a device or a ``/proc``-like pseudo file. md5lint never opens those, because a
FIFO blocks forever, a device may act on being opened, and a pseudo file such as
``/proc/self/environ`` holds the machine's secrets, not a model. The run goes on with the other
files; this diagnostic is an error, so the exit code says the check was incomplete.

It is made by the command line's input collection, not by a check of a document, so it has no
options; ``select``/``ignore``, ``severity``, ``per-file-ignores`` and the baseline apply to it
like to any other rule.

Special files that a folder walk comes across (FIFOs, sockets, devices, pseudo files) and symlinks
that lead outside the checked folders are not this rule: they are *skipped* with a one-line notice
(``path: skipped (reason)``) above the summary of the text formats, on stderr for the others, and do
not change the exit code.

Why it matters
--------------
This is not an engine behaviour: it guards md5lint's promise that every input gets a report and
that one bad input never hides the others (docs/engine.md §1.8 explains why the engine stops
at the first error, which md5lint must not do). Before, one unreadable file aborted the whole run,
a folder it could not enter was skipped with "All checks passed", and a symlink to
``/proc/self/environ`` printed the environment into the report.

Example
-------
```text
models/secret.md5mesh:1:1: MD903 error: Not read: a /proc-like pseudo file [unreadable-file]
models/locked:1:1: MD903 error: Not read: cannot enter the folder: permission denied [unreadable-file]
```

Use instead
-----------
```text
Fix the permissions or the symlink, or exclude the path (exclude = ["models/locked"] in the
configuration).
```
"""
from __future__ import annotations

from typing import Iterator

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD903", name="unreadable-file", severity="error",
      targets=("md5mesh", "md5anim", "md5camera", "unknown", "def"),
      help="Make the file a readable regular file inside the checked folders, or exclude it")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    """Findings are made by the command line's input collection (app/inputs.py); nothing to check here."""
    return iter(())
