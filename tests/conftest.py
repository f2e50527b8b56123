import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

CORPUS = Path(os.environ.get("MD5LINT_CORPUS", ROOT.parent / "shared" / "corpus"))
GEN_MD5 = Path(os.environ.get("MD5LINT_GEN", ROOT.parent / "shared" / "tools" / "gen_md5.py"))


@pytest.fixture(scope="session")
def corpus_dir() -> Path:
    if not CORPUS.is_dir():
        pytest.skip(f"corpus not found at {CORPUS}")
    return CORPUS


def corpus_files():
    if not CORPUS.is_dir():
        return []
    return sorted(p for p in CORPUS.rglob("*") if p.suffix in (".md5mesh", ".md5anim", ".md5camera"))
