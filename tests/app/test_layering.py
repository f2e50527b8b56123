"""Dependencies run schemas <- rules <- app: schemas imports neither, rules never imports app."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

from tests.paths import ROOT

FORBIDDEN = {"schemas": {"rules", "app"}, "rules": {"app"}}


def imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name.split(".")[0], node.lineno
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module.split(".")[0], node.lineno


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_layering(package):
    bad = [f"{p.relative_to(ROOT)}:{line} imports {mod}"
           for p in sorted((ROOT / package).rglob("*.py"))
           for mod, line in imports(p) if mod in FORBIDDEN[package]]
    assert not bad, "\n".join(bad)


def test_layering_test_sees_imports(tmp_path):
    f = tmp_path / "x.py"
    f.write_text("from app.cli import main\nimport rules.engine\n")
    assert {m for m, _ in imports(f)} == {"app", "rules"}
