"""`exclude` globs skip files found in folders; --force-exclude applies them to named files (pre-commit)."""
from __future__ import annotations

import json
import shutil

from tests.helpers import md5lint
from tests.paths import DOCS, EXAMPLES

GOOD = EXAMPLES / "valid" / "door.md5mesh"
BAD = EXAMPLES / "broken" / "crate.md5mesh"


def run(*args, cwd):
    return md5lint("check", *args, cwd=cwd)


def project(tmp_path, exclude='["legacy", "*.old.md5mesh"]'):
    (tmp_path / "pyproject.toml").write_text(f"[tool.md5lint]\nexclude = {exclude}\n")
    shutil.copy(GOOD, tmp_path / "door.md5mesh")
    (tmp_path / "legacy").mkdir()
    shutil.copy(BAD, tmp_path / "legacy" / "crate.md5mesh")
    shutil.copy(BAD, tmp_path / "crate.old.md5mesh")
    return tmp_path


def checked(p):
    return sorted(f["path"] for f in json.loads(p.stdout)["files"])


def test_folder_walk_skips_excluded(tmp_path):
    p = run("--format", "json", ".", cwd=project(tmp_path))
    assert p.returncode == 0, p.stderr
    assert checked(p) == ["door.md5mesh"]


def test_named_files_are_checked_unless_force_exclude(tmp_path):
    d = project(tmp_path)
    p = run("--format", "json", "legacy/crate.md5mesh", "crate.old.md5mesh", cwd=d)
    assert p.returncode == 1 and checked(p) == ["crate.old.md5mesh", "legacy/crate.md5mesh"]
    p = run("--format", "json", "--force-exclude", "legacy/crate.md5mesh", "crate.old.md5mesh", "door.md5mesh",
            cwd=d)
    assert p.returncode == 0 and checked(p) == ["door.md5mesh"]


def test_bad_exclude_value_is_a_usage_error(tmp_path):
    p = run(".", cwd=project(tmp_path, exclude='"legacy"'))
    assert p.returncode == 2 and "exclude must be a list" in p.stderr


def test_show_settings_lists_exclude(tmp_path):
    p = run("--show-settings", ".", cwd=project(tmp_path))
    assert p.returncode == 0 and '"legacy"' in p.stdout


def test_documented_configuration_is_valid(tmp_path):
    """The example in docs/ci.md's Configuration section is accepted as written."""
    doc = (DOCS / "ci.md").read_text()
    block = doc.split("## Configuration")[1].split("```toml")[1].split("```")[0]
    (tmp_path / "pyproject.toml").write_text(block)
    shutil.copy(GOOD, tmp_path / "door.md5mesh")
    p = run("--show-settings", "door.md5mesh", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "tolerance" in p.stdout and '"legacy"' in p.stdout
