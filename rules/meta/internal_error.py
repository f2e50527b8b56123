"""A check could not finish because of a bug in md5lint itself.

What it does
------------
Reports, at the top of the file, that one of md5lint's own checks raised an unexpected exception
on this file, naming the check and the exception. The other checks still ran and their findings
are reported. The CLI exits with code 2 when this rule fires, because a crashed check cannot vouch
for the file; the REST service still answers with a report (never a 500).

Why it matters
--------------
This is not an engine behaviour: it guards md5lint's promise that every input, however broken,
gets a report (docs/engine.md §1.8 explains why the engine itself stops at the first load
error, which md5lint must never do). Without it a bug in one rule would lose every other finding,
or turn a broken file into a silent pass.

Example
-------
```text
crash.md5mesh:1:1: MD902 error: Check weight-sum-not-one failed on this file (IndexError: ...);
the file was not fully checked. Please report this bug with the file. [internal-error]
```

Use instead
-----------
```text
Report the file and the message to the md5lint maintainers; until a fixed release, use
--ignore weight-sum-not-one to check the file with the other rules.
```
"""
from __future__ import annotations

from typing import Iterator

from rules.base import TARGETS, Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD902", name="internal-error", severity="error", targets=TARGETS,
      help="Report this bug to md5lint with the file; the rest of the report is still valid")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    """Findings are made by rules.engine when another rule raises; nothing to check here."""
    return iter(())
