"""The version constant matches the package metadata."""
import tomllib
from pathlib import Path

import app


def test_version_matches_pyproject():
    meta = tomllib.loads((Path(__file__).resolve().parent.parent / "pyproject.toml").read_text())
    assert app.__version__ == meta["project"]["version"]
