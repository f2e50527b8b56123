"""Forwarding of the reader's own issues (lexical and grammar defects) as rule findings.

The reader (schemas/reader) reports what it notices while reading as ``ReaderIssue``s named by
their catalogue rule; each rule module in rules/syntax (and the reader-reported structure rules)
forwards the issues carrying its name, so selection, severity and suppression work the same as
for every other rule.
"""
from __future__ import annotations

from typing import Iterator

from rules.base import Finding

READER_TARGETS = ("md5mesh", "md5anim", "md5camera", "unknown")   # unknown: not recognisably MD5


def reader_findings(ctx, name: str) -> Iterator[Finding]:
    for issue in ctx.doc.issues:
        if issue.rule == name:
            yield Finding(issue.message, start=issue.start, end=issue.end, path=issue.path)
