"""One defect, one diagnostic (issue #10 item 4): single-defect mutants of valid files (tests/mutants.py)
get their own rule's diagnostic and at most 2 others in 99% of mutants, never more than 10.

Runs on generated files always, and on the corpus's small files when it is present.
"""
from __future__ import annotations

from collections import Counter

import pytest

from tests.conftest import corpus_files
from tests.generate import make_anim, make_mesh
from tests.helpers import InputFile, check_files
from tests.mutants import extra_findings, mutants


def _seeds():
    out = []
    for s in range(3):
        m = make_mesh(joints=12, verts=120 + 40 * s, seed=s)
        out += [("gen.md5mesh", m.data), ("gen.md5anim", make_anim(m, frames=12, seed=s).data)]
    return out


def _corpus():
    return [(p.name, p.read_bytes()) for p in corpus_files()
            if p.suffix in (".md5mesh", ".md5anim") and p.stat().st_size < 120_000]


def _diags(name: str, data: bytes):
    return check_files([InputFile(name, data)], disk=False)[0].diagnostics


def _run(seeds, per_seed: int):
    extra, missed, worst = Counter(), Counter(), []
    for name, data in seeds:
        original = _diags(name, data)
        if any(d.rule == "unsupported-version" for d in original):
            continue
        kind = name.rsplit(".", 1)[1]
        for seed in range(per_seed):
            for mu in mutants(data, kind, seed=seed):
                got = _diags(name, mu.data)
                assert not any(d.code == "MD902" for d in got), (mu.name, name)
                if not any(d.rule == mu.rule for d in got):
                    missed[mu.name] += 1
                more = extra_findings(original, got, mu.rule)
                extra[len(more)] += 1
                if len(more) > 2:
                    worst.append((len(more), mu.name, name, Counter(d.rule for d in more).most_common(3)))
    return extra, missed, worst


def _check(extra: Counter, worst):
    total = sum(extra.values())
    assert total > 0
    within = sum(n for k, n in extra.items() if k <= 2)
    print(f"\n{total} mutants; extra findings: {sorted(extra.items())}")
    assert within >= 0.99 * total, f"only {within} of {total} mutants have at most 2 extra findings: {worst[:5]}"
    assert max(extra) <= 10, f"a mutant has {max(extra)} extra findings: {sorted(worst, reverse=True)[:3]}"


def test_generated_mutants_give_one_diagnostic_per_defect():
    extra, missed, worst = _run(_seeds(), per_seed=3)
    assert not missed, f"the defect's own rule did not fire: {dict(missed)}"
    _check(extra, worst)


@pytest.mark.skipif(not corpus_files(), reason="corpus not present")
def test_corpus_mutants_give_one_diagnostic_per_defect():
    extra, _, worst = _run(_corpus(), per_seed=1)
    _check(extra, worst)


def test_a_truncated_anim_says_where_it_ends():
    m = make_mesh(joints=6, verts=60, seed=4)
    a = make_anim(m, frames=50, seed=4).data
    cut = a[: a.index(b"frame 12 {") + len(b"frame 12 {\n\t")] + b"0.5"
    diags = _diags("a.md5anim", cut)
    eof = [d for d in diags if d.rule == "unexpected-eof"]
    assert len(eof) == 1 and "inside frame 12 of 50" in eof[0].message, [d.message for d in diags]
    assert not [d for d in diags if d.rule in ("frame-count-mismatch", "frame-component-count-mismatch",
                                                "bounds-count-mismatch")]


def test_a_truncated_mesh_says_where_it_ends_and_nothing_else():
    m = make_mesh(joints=6, verts=300, seed=5).data
    cut = m[: m.index(b"weight 100 ")]
    diags = _diags("m.md5mesh", cut)
    assert [d.rule for d in diags] == ["unexpected-eof"], [(d.rule, d.message) for d in diags]
    assert "mesh 0's weights (100 of" in diags[0].message
