import sys
from pathlib import Path

import pytest

if str(Path(__file__).resolve().parent.parent) not in sys.path:      # the repository, importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tests.paths import CORPUS  # noqa: E402  (the paths of the tests: tests/paths.py)


@pytest.fixture(scope="session")
def corpus_dir() -> Path:
    if not CORPUS.is_dir():
        pytest.skip(f"corpus not found at {CORPUS}")
    return CORPUS


def corpus_files():
    if not CORPUS.is_dir():
        return []
    return sorted(p for p in CORPUS.rglob("*") if p.suffix in (".md5mesh", ".md5anim", ".md5camera"))


# ---- every MD902 is a bug: no test may produce one unless it plants the crash itself ----------

def pytest_configure(config):
    config.addinivalue_line("markers", "allow_md902: the test plants a crash and expects MD902 internal-error")


@pytest.fixture(autouse=True)
def no_internal_errors(request, monkeypatch):
    """Fail any test in whose process a check or the reader raised (MD902 internal-error), even
    when the test itself only looks at other findings: the engine turns a crash into a diagnostic,
    so without this a crashing rule would leave robustness, fixture and corpus tests green.
    Tests that plant a crash say so with ``@pytest.mark.allow_md902``."""
    from app import pipeline
    from rules import engine
    seen: list[str] = []
    original = engine.internal_error

    def recording(what, e, rc, source):
        seen.append(f"{what}: {type(e).__name__}: {e}")
        return original(what, e, rc, source)

    monkeypatch.setattr(engine, "internal_error", recording)
    monkeypatch.setattr(pipeline, "internal_error", recording)
    yield seen
    if seen and request.node.get_closest_marker("allow_md902") is None:
        pytest.fail(f"MD902 internal-error during the test (a bug): {seen[:3]}", pytrace=False)
