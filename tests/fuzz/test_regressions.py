"""Minimal reproducers of the crash classes fuzzing found (tests/fixtures/regressions/).

Every file there goes through ``pipeline.check``, grouped by stem: ``x.md5mesh`` and ``x.md5anim``
(and ``x.def``, ``x.md5camera``) are checked together, in a folder of their own so they pair. An
optional ``x.config.json`` gives the LintConfig (``{"config": {...}}``) the crash needs. Each
file's first line is ``// regression: <what crashed>``. The check must not raise and no rule may
raise (MD902), whatever the diagnostics are; and, the files being tiny, the check must take
less than ``MAX_CPU`` CPU seconds (reproducers of cost bombs say ``(cost)`` in their first line).
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from app.pipeline import InputFile, check, make_report
from app.plan import Plan
from rules.config import LintConfig
from rules.engine import INTERNAL_ERROR, resolve

FOLDER = Path(__file__).resolve().parents[1] / "fixtures" / "regressions"
SUFFIXES = (".md5mesh", ".md5anim", ".md5camera", ".def")
MAX_CPU = 2.0   # seconds for a group of files of a few hundred bytes (a correct check takes ~0.02 s)


def groups() -> dict[str, list[Path]]:
    out: dict[str, list[Path]] = {}
    for p in sorted(FOLDER.glob("*")):
        if p.suffix in SUFFIXES:
            out.setdefault(p.stem, []).append(p)
    return out


GROUPS = groups()


def test_every_reproducer_says_what_crashed():
    assert GROUPS, f"no reproducers in {FOLDER}"
    for files in GROUPS.values():
        for p in files:
            first = p.read_bytes().split(b"\n", 1)[0]
            assert first.startswith(b"// regression: "), f"{p.name}: first line must be '// regression: ...'"


@pytest.mark.parametrize("stem", sorted(GROUPS))
def test_regression_gets_a_report(stem):
    cfg_file = FOLDER / f"{stem}.config.json"
    config = json.loads(cfg_file.read_text()).get("config", {}) if cfg_file.exists() else {}
    plan = Plan(rc=resolve(LintConfig(**config)), disk=False)
    inputs = [InputFile(f"{stem}/{p.name}", p.read_bytes()) for p in GROUPS[stem]]
    t0 = time.process_time()
    try:
        reports = check(plan, inputs)
        make_report(reports).model_dump_json()
    except Exception as e:  # noqa: BLE001
        pytest.fail(f"{stem}: pipeline.check raised {type(e).__name__}: {e}")
    cpu = time.process_time() - t0
    crashed = [f"{r.path}: {d.message}" for r in reports for d in r.diagnostics if d.code == INTERNAL_ERROR]
    assert not crashed, f"{stem}: MD902 internal-error:\n" + "\n".join(crashed)
    assert cpu < MAX_CPU, f"{stem}: {cpu:.2f} CPU seconds for {sum(len(i.data) for i in inputs)} bytes"
