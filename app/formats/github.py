"""github: GitHub Actions workflow-command annotations.

GitHub shows at most 10 error, 10 warning and 10 notice annotations per step, so they are spent on
distinct problems: findings are grouped by (file, rule, severity), every group gets one annotation
before any group gets a second, errors come before warnings and warnings before notices, and the
last annotation of a group says how many more of it the file has ("... and 228 more
weight-sum-not-one in this file"). When anything is left out, one closing notice (which takes a
notice slot) says what, and where to see everything: the step log, where every finding is also
printed as a plain concise line, and a SARIF report (``--output sarif:md5lint.sarif``).
Each annotation's message ends with the rule's help line.
Escaping follows actions/toolkit: ``%``, CR and LF in the message; also ``:`` and ``,`` in
properties.
"""
from __future__ import annotations

from collections import Counter

from app.formats import headline, plural, skipped_lines, summary_line

LIMIT = 10
COMMAND = {"error": "error", "warning": "warning", "info": "notice"}
LEVELS = ("error", "warning", "info")
SHOWN_RULES = 5            # rules named in the closing notice


def escape_data(s: str) -> str:
    return s.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(s: str) -> str:
    return escape_data(s).replace(":", "%3A").replace(",", "%2C")


def annotation(path: str, d, more: int = 0) -> str:
    props = [("file", path), ("line", d.line), ("col", d.column), ("endLine", d.end_line),
             ("endColumn", d.end_column), ("title", f"{d.code} {d.rule}")]
    prop = ",".join(f"{k}={escape_property(str(v))}" for k, v in props)
    msg = d.message
    if more:
        msg += f" (… and {more:,} more {d.rule} in this file)"
    if getattr(d, "help", None):
        msg += f"\nhelp: {d.help}"
    return f"::{COMMAND[d.severity]} {prop}::{escape_data(msg)}"


def plan(report, limit: int = LIMIT) -> tuple[list[tuple[str, object, int]], list[tuple[str, object]]]:
    """(annotated, left_out): which findings get an annotation, each with how many more of its
    group are not annotated (on the group's last annotation, else 0), and the findings left out.

    Per level, groups (file, rule) in report order get their first finding annotated, then their
    second, and so on, until the level's ``limit`` is spent; when anything is left out one notice
    slot is kept for the closing notice."""
    groups: dict[str, dict[tuple[str, str], list]] = {lvl: {} for lvl in LEVELS}
    for f in report.files:
        for d in f.diagnostics:
            groups[d.severity].setdefault((f.path, d.code), []).append(d)
    counts = {lvl: sum(len(g) for g in groups[lvl].values()) for lvl in LEVELS}
    budget = {lvl: limit for lvl in LEVELS}
    if any(counts[lvl] > limit for lvl in LEVELS):
        budget["info"] = limit - 1          # the closing notice
    annotated: list[tuple[str, object, int]] = []
    left_out: list[tuple[str, object]] = []
    order = {id(d): i for i, (_, d) in enumerate(_in_report_order(report))}
    for lvl in LEVELS:
        taken: dict[tuple[str, str], int] = {key: 0 for key in groups[lvl]}
        room = budget[lvl]
        depth = 0
        while room > 0 and any(taken[k] < len(g) for k, g in groups[lvl].items()):
            for key, g in groups[lvl].items():
                if room == 0:
                    break
                if depth < len(g):
                    taken[key] += 1
                    room -= 1
            depth += 1
        chosen = []
        for key, g in groups[lvl].items():
            n = taken[key]
            for i, d in enumerate(g[:n]):
                chosen.append((key[0], d, len(g) - n if i == n - 1 else 0))
            left_out.extend((key[0], d) for d in g[n:])
        chosen.sort(key=lambda t: order[id(t[1])])
        annotated.extend(chosen)
    return annotated, left_out


def _in_report_order(report):
    for f in report.files:
        for d in f.diagnostics:
            yield f.path, d


def closing_notice(annotated, left_out, total: int) -> str:
    """What was left out (per rule, most first; how many file/rule groups got no annotation at all)
    and how to see all of it."""
    by_rule = Counter(d.rule for _, d in left_out)
    files = len({p for p, _ in left_out})
    seen = {(p, d.code, d.severity) for p, d, _ in annotated}
    unseen = len({(p, d.code, d.severity) for p, d in left_out} - seen)
    ranked = by_rule.most_common()
    cut = SHOWN_RULES if len(ranked) > SHOWN_RULES + 1 else len(ranked)
    named = ", ".join(f"{n:,} {rule}" for rule, n in ranked[:cut])
    if cut < len(ranked):
        rest = sum(n for _, n in ranked[cut:])
        named += f" and {rest:,} of {len(ranked) - cut:,} other rules"
    none = f"; {plural(unseen, 'file/rule pair')} got none" if unseen else ""
    return (f"md5lint: {len(left_out):,} of {total:,} findings (in {plural(files, 'file')}) are not annotated "
            f"(GitHub shows at most {LIMIT} per severity per step, spent on distinct file/rule pairs "
            f"first{none}): {named}. Every finding is listed in this step's log; for all of them "
            "as code-scanning alerts, add `--output sarif:md5lint.sarif` and upload the file (docs/ci.md).")


def render(ctx) -> str:
    report = ctx.report
    annotated, left_out = plan(report)
    total = len(annotated) + len(left_out)
    out = [annotation(p, d, more) for p, d, more in annotated]
    if left_out:
        out.append(f"::notice title={escape_property('md5lint')}::"
                   f"{escape_data(closing_notice(annotated, left_out, total))}")
    for f in report.files:
        for d in f.diagnostics:
            out.append(headline(f.path, d, unsafe_fixes=ctx.unsafe_fixes))
    out.extend(skipped_lines(ctx))
    out.append(summary_line(report, ctx.unsafe_fixes))
    return "\n".join(out) + "\n"
