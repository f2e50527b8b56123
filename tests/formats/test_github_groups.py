"""GitHub annotations go to distinct problems first: (file, rule) groups, errors before warnings,
each group's count on its annotation, one closing notice saying what was left out and where to see it."""
from __future__ import annotations

from collections import Counter

from app.formats import github

from .conftest import annotations, diag, rendered, report

NEAR_IDENTICAL = [diag("warning", 10 + i, msg=f"Vert {i} of mesh 0: the biases sum to 0.75",
                       path=f"meshes[0].verts[{i}]") for i in range(300)]
OTHERS = [
    ("b.md5mesh", [diag("error", 5, code="MD403", rule="weight-joint-out-of-range", msg="joint 5")]),
    ("c.md5anim", [diag("error", 6, code="MD104", rule="invalid-frame-rate", msg="frameRate 0")]),
    ("d.md5mesh", [diag("warning", 3, code="MD305", rule="duplicate-joint-name", msg="dup")]),
    ("e.md5mesh", [diag("warning", 4, code="MD306", rule="invalid-quaternion", msg="quat")]),
    ("f.md5mesh", [diag("info", 7, code="MD407", rule="degenerate-triangle", msg="degenerate")]),
]


def _group(a: str) -> tuple[str, str]:
    props = a.split(" ", 1)[1].split("::", 1)[0]
    kv = dict(p.split("=", 1) for p in props.split(","))
    return kv.get("file", ""), kv.get("title", "")


def test_distinct_problems_are_annotated_before_any_repeat():
    rep = report(("a.md5mesh", NEAR_IDENTICAL), *OTHERS)
    out = rendered("github", rep)
    ann = annotations(out)
    kinds = [a.split(" ", 1)[0] for a in ann]
    # errors, then warnings, then notices; the closing notice last
    assert kinds == sorted(kinds[:-1], key=["::error", "::warning", "::notice"].index) + ["::notice"]
    assert kinds.count("::error") == 2 and kinds.count("::warning") == 10 and kinds.count("::notice") == 2
    groups = Counter(_group(a) for a in ann[:-1])
    # every distinct (file, rule) got an annotation; only the big group got repeats (10 - 2 others)
    assert set(groups) == {("a.md5mesh", "MD405 weight-sum-not-one"), ("b.md5mesh", "MD403 weight-joint-out-of-range"),
                           ("c.md5anim", "MD104 invalid-frame-rate"), ("d.md5mesh", "MD305 duplicate-joint-name"),
                           ("e.md5mesh", "MD306 invalid-quaternion"), ("f.md5mesh", "MD407 degenerate-triangle")}
    assert groups[("a.md5mesh", "MD405 weight-sum-not-one")] == 8
    # the big group's last annotation counts the rest of it
    mine = [a for a in ann if a.startswith("::warning file=a.md5mesh")]
    assert all("more weight-sum-not-one" not in a for a in mine[:-1])
    assert "(… and 292 more weight-sum-not-one in this file)" in mine[-1]
    # the closing notice: what was left out and how to see everything
    closing = ann[-1]
    assert closing.startswith("::notice title=md5lint::")
    assert "292 of 305 findings" in closing and "292 weight-sum-not-one" in closing
    assert "--output sarif:md5lint.sarif" in closing and "step's log" in closing
    # the full concise list is still in the log
    assert sum(1 for s in out.splitlines() if s.endswith("[weight-sum-not-one]")) == 300
    assert out.splitlines()[-1].startswith("Found 2 errors, 302 warnings and 1 info")


def test_more_groups_than_slots_each_slot_is_a_distinct_group():
    many = [(f"m{i:02}.md5mesh", [diag("warning", 1 + j, msg=f"{i}/{j}") for j in range(30)]) for i in range(15)]
    ann = annotations(rendered("github", report(*many)))
    warnings = [a for a in ann if a.startswith("::warning")]
    assert len(warnings) == 10 and len({_group(a) for a in warnings}) == 10     # no repeat
    assert all("(… and 29 more weight-sum-not-one in this file)" in a for a in warnings)
    closing = ann[-1]
    assert "440 of 450 findings (in 15 files)" in closing
    assert "5 file/rule pairs got none" in closing


def test_notice_slot_is_kept_for_the_closing_notice():
    infos = [(f"i{i}.md5mesh", [diag("info", 1, code="MD407", rule="degenerate-triangle")]) for i in range(12)]
    ann = annotations(rendered("github", report(*infos)))
    assert [a.split(" ", 1)[0] for a in ann].count("::notice") == 10       # 9 findings + the closing one
    assert ann[-1].startswith("::notice title=md5lint::") and "3 of 12 findings" in ann[-1]


def test_no_closing_notice_within_the_limits_and_help_in_each_annotation():
    ann = annotations(rendered("github", report(*OTHERS)))
    assert len(ann) == 5 and not any("title=md5lint" in a for a in ann)
    assert all(a.endswith("%0Ahelp: Renormalise the vert's weights so their biases sum to 1") for a in ann)
    assert not any("more" in a for a in ann)           # groups of one: no count


def test_plan_keeps_report_order_within_a_level():
    rep = report(("a.md5mesh", [diag("warning", 1), diag("warning", 2, code="MD306", rule="invalid-quaternion"),
                                diag("warning", 3)]))
    annotated, left_out = github.plan(rep)
    assert [d.line for _, d, _ in annotated] == [1, 2, 3] and not left_out
    assert [more for _, _, more in annotated] == [0, 0, 0]
