"""The version constant matches the package metadata."""
import tomllib

import app
from tests.paths import ROOT


def test_version_matches_pyproject():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert app.__version__ == meta["project"]["version"]
