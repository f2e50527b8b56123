"""A bounded fuzzing run of the whole check pipeline (the engine: tests/fuzz/harness.py).

Runs for ``MD5LINT_FUZZ_SECONDS`` seconds (default 60) with seed ``MD5LINT_FUZZ_SEED`` (default 0)
and asserts that no input made ``pipeline.check`` raise, that no rule raised (MD902 internal-error,
counted even when a suppression or the cap would hide it), and that no input took longer than
``MD5LINT_FUZZ_TIMEOUT`` seconds (default 10; inputs are at most 64 KB). The failing inputs are
saved under tests/artifacts/fuzz/ (git-ignored) with their pair partners and configuration;
``python bench/fuzz.py --replay DIR`` re-runs one. Longer campaigns: ``bench/fuzz.py``.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

from tests.fuzz import harness

SECONDS = float(os.environ.get("MD5LINT_FUZZ_SECONDS", "60"))
SEED = int(os.environ.get("MD5LINT_FUZZ_SEED", "0"))
TIMEOUT = float(os.environ.get("MD5LINT_FUZZ_TIMEOUT", "10"))
ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts" / "fuzz"


def test_fuzz_pipeline_never_raises_and_no_rule_crashes():
    shutil.rmtree(ARTIFACTS, ignore_errors=True)
    res = harness.campaign(SECONDS, SEED, corpus=harness.DEFAULT_CORPUS, out=ARTIFACTS, keep=2, timeout=TIMEOUT)
    print(res.summary(limit=100))
    assert res.tried > 0
    failed = res.crashes + res.md902 + res.timeouts
    assert not failed, (
        f"fuzzing found {len(res.crashes)} distinct crashes, {len(res.md902)} distinct MD902 internal errors "
        f"and {len(res.timeouts)} distinct timeouts in {res.tried} inputs (inputs saved under {ARTIFACTS}; "
        f"replay one with: python bench/fuzz.py --replay DIR)\n" + res.summary(limit=15))
