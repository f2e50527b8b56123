"""An inline `md5lint: ignore[...]` suppression that suppressed nothing.

What it does
------------
Reports a suppression comment, or one rule listed in it, that matched no diagnostic. md5lint
understands two inline suppression comments (they are ordinary ``//`` comments, so the engine
ignores them and the file stays valid):

* ``// md5lint: ignore[rule-or-code, ...] -- reason`` hides the listed rules' diagnostics that
  start on the comment's own line or on the line after it;
* ``// md5lint: ignore-file[rule-or-code, ...] -- reason`` anywhere in the file hides the listed
  rules' diagnostics in the whole file.

A list entry is a rule name (``degenerate-triangle``), a code (``MD404``), a code prefix
(``MD4``) or ``ALL``. The ``-- reason`` part is free text and recommended. A comment inside a
quoted string is not a suppression. This rule also reports list entries that name no known rule.

This finding is computed by the suppression layer (``app/suppressions.py``) after all other rules
ran, not by a check of the document alone; it honours ``select``/``ignore``, ``severity`` and
``per-file-ignores`` like any other rule. Because exporters rewrite files and drop comments, the
baseline (``--baseline``) and ``per-file-ignores`` are the primary ways to accept known findings;
inline comments suit hand-maintained files.

Why it matters
--------------
A suppression outlives the defect it was written for: once a file is fixed or re-exported the
comment silently hides the next, possibly real, problem of that rule on that line. Reporting
unused suppressions keeps them honest, like ruff's RUF100 or ESLint's
``--report-unused-disable-directives``. The engine itself never looks at these comments
(docs/engine.md §1: ``//`` comments are skipped by the lexer).

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}

mesh {
	shader "models/box"
	numverts 3
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	numtris 1
	// md5lint: ignore[degenerate-triangle] -- the triangle below is not degenerate any more
	tri 0 0 1 2
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```

Use instead
-----------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}

mesh {
	shader "models/box"
	numverts 3
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	numtris 1
	tri 0 0 1 2
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```
"""
from __future__ import annotations

from typing import Iterator

from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


@rule(code="MD901", name="unused-suppression", severity="info",
      targets=("md5mesh", "md5anim", "md5camera"),
      help="Remove the unused suppression (or the unused rule in it)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    # Computed by the suppression layer (app/suppressions.py), which sees every other rule's
    # diagnostics; the document alone gives nothing to report.
    return iter(())
