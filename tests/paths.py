"""Where things are, for every test module whatever folder it is in (``from tests.paths import ROOT``).

Stdlib only: tests/conftest.py, bench/ and subprocesses may import it too.
"""
from __future__ import annotations

import os
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent       # the repository (the working tree under test)
TESTS = ROOT / "tests"
DATA = TESTS / "data"                                # third-party data files (tests/data/README.md)
FIXTURES = TESTS / "fixtures"                        # rule fixtures, fuzz regressions
ARTIFACTS = TESTS / "artifacts"                      # kept between runs, git-ignored
EXAMPLES = ROOT / "examples"
DOCS = ROOT / "docs"
SARIF_SCHEMA = DATA / "sarif-schema-2.1.0.json"

# the shared corpus and its generator (../shared/ next to the repository, or the environment)
CORPUS = Path(os.environ.get("MD5LINT_CORPUS", ROOT.parent / "shared" / "corpus"))
GEN_MD5 = Path(os.environ.get("MD5LINT_GEN", ROOT.parent / "shared" / "tools" / "gen_md5.py"))
