"""Configuration files: discovery (closest wins), validation (exit 2), every key's effect."""
from __future__ import annotations

import json

import pytest

from tests.helpers import md5lint, write
from tests.seeds import MESH_BAD, MESH_INFO, MESH_OK


def rules_of(stdout: str) -> set[str]:
    return {d["rule"] for f in json.loads(stdout)["files"] for d in f["diagnostics"]}


def test_pyproject_table_is_found_walking_up(tmp_path):
    write(tmp_path, "pyproject.toml", '[project]\nname = "x"\n\n[tool.md5lint]\nignore = ["weight-joint-out-of-range"]\n')
    write(tmp_path, "models/deep/box.md5mesh", MESH_BAD)
    r = md5lint("check", "--format", "json", "models", cwd=tmp_path)
    assert "weight-joint-out-of-range" not in rules_of(r.stdout) and r.returncode == 0


def test_closest_config_wins_per_file(tmp_path):
    write(tmp_path, "md5lint.toml", 'ignore = ["MD4"]\n')
    write(tmp_path, "a/box.md5mesh", MESH_BAD)
    write(tmp_path, "b/md5lint.toml", 'select = ["ALL"]\n')
    write(tmp_path, "b/box.md5mesh", MESH_BAD)
    r = md5lint("check", "--format", "json", ".", cwd=tmp_path)
    files = {f["path"]: {d["rule"] for d in f["diagnostics"]} for f in json.loads(r.stdout)["files"]}
    assert "weight-joint-out-of-range" not in files["a/box.md5mesh"]
    assert "weight-joint-out-of-range" in files["b/box.md5mesh"]
    assert r.returncode == 1


def test_pyproject_without_table_is_skipped(tmp_path):
    write(tmp_path, "md5lint.toml", 'ignore = ["MD4"]\n')
    write(tmp_path, "sub/pyproject.toml", '[project]\nname = "x"\n')
    write(tmp_path, "sub/box.md5mesh", MESH_BAD)
    r = md5lint("check", "sub/box.md5mesh", cwd=tmp_path)
    assert r.returncode == 0


def test_config_flag_and_isolated(tmp_path):
    write(tmp_path, "md5lint.toml", 'ignore = ["MD4"]\n')
    write(tmp_path, "other.toml", 'select = ["ALL"]\n')
    write(tmp_path, "box.md5mesh", MESH_BAD)
    assert md5lint("check", "box.md5mesh", cwd=tmp_path).returncode == 0
    assert md5lint("check", "--isolated", "box.md5mesh", cwd=tmp_path).returncode == 1
    assert md5lint("check", "--config", "other.toml", "box.md5mesh", cwd=tmp_path).returncode == 1
    r = md5lint("check", "--config", "missing.toml", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 2 and "not found" in r.stderr


@pytest.mark.parametrize("text,needle", [
    ('selekt = ["ALL"]\n', "unknown key 'selekt'"),
    ('fail_on = "error"\n', "use 'fail-on'"),
    ('ignore = ["no-such-rule"]\n', "no-such-rule"),
    ('select = "MD"\nignore = [3]\n', "ignore"),
    ('[severity]\ndegenerate-triangle = "fatal"\n', "fatal"),
    ('[severity]\nnope-rule = "error"\n', "nope-rule"),
    ('fail-on = "sometimes"\n', "sometimes"),
    ('max-diagnostics-per-file = -1\n', "max-diagnostics-per-file"),
    ('[per-file-ignores]\n"*.md5mesh" = ["bogus"]\n', "bogus"),
    ('[rules.no-such-rule]\nx = 1\n', "no-such-rule"),
    ('[rules.weight-sum-not-one]\nno-such-option = 1\n', "no-such-option"),
    ('[rules.weight-sum-not-one]\ntolerance = "lots"\n', "weight-sum-not-one"),
    ('this is = not toml ]]\n', "invalid TOML"),
    ('disk-pairing = "no"\n', "disk-pairing must be true or false"),
    ('disk-bounds = 1\n', "disk-bounds must be true or false"),
    ('pairs = ["a.md5mesh"]\n', "pairs must be a table"),
    ('[pairs]\n"a.md5mesh" = []\n', "pairs.'a.md5mesh'"),
    ('[pairs]\n"a.md5mesh" = [3]\n', "pairs.'a.md5mesh'"),
    ('[pairs]\n"../up/a.md5mesh" = ["*.md5anim"]\n', "no '..'"),
    ('[pairs]\n"a.md5mesh" = ["../*.md5anim"]\n', "no '..'"),
    ('disk_pairing = false\n', "use 'disk-pairing'"),
])
def test_bad_configuration_exits_2_with_clear_message(tmp_path, text, needle):
    write(tmp_path, "md5lint.toml", text)
    write(tmp_path, "box.md5mesh", MESH_OK)
    r = md5lint("check", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 2, r.stdout
    assert needle in r.stderr and "md5lint.toml" in r.stderr


def test_rule_options_are_passed_to_rules(tmp_path):
    # biases summing to 0.9: weight-sum-not-one fires with the default tolerance, not with 0.2
    mesh = MESH_OK.replace("weight 2 0 1 ( 0 1 0 )", "weight 2 0 0.9 ( 0 1 0 )")
    write(tmp_path, "box.md5mesh", mesh)
    r = md5lint("check", "--format", "json", "box.md5mesh", cwd=tmp_path)
    assert "weight-sum-not-one" in rules_of(r.stdout)
    write(tmp_path, "md5lint.toml", "[rules.weight-sum-not-one]\ntolerance = 0.2\n")
    r = md5lint("check", "--format", "json", "box.md5mesh", cwd=tmp_path)
    assert "weight-sum-not-one" not in rules_of(r.stdout), r.stderr


def test_per_file_ignores(tmp_path):
    write(tmp_path, "md5lint.toml", '[per-file-ignores]\n"legacy/*.md5mesh" = ["weight-joint-out-of-range"]\n')
    write(tmp_path, "legacy/box.md5mesh", MESH_BAD)
    write(tmp_path, "new/box.md5mesh", MESH_BAD)
    r = md5lint("check", "--format", "json", ".", cwd=tmp_path)
    files = {f["path"]: f for f in json.loads(r.stdout)["files"]}
    assert not files["legacy/box.md5mesh"]["diagnostics"]
    assert files["legacy/box.md5mesh"]["suppressed"] >= 1
    assert any(d["rule"] == "weight-joint-out-of-range" for d in files["new/box.md5mesh"]["diagnostics"])


def test_basename_glob_in_per_file_ignores(tmp_path):
    write(tmp_path, "md5lint.toml", '[per-file-ignores]\n"box*.md5mesh" = ["MD4"]\n')
    write(tmp_path, "x/y/box1.md5mesh", MESH_BAD)
    assert md5lint("check", ".", cwd=tmp_path).returncode == 0


def test_severity_and_fail_on_keys(tmp_path):
    write(tmp_path, "tri.md5mesh", MESH_INFO)
    write(tmp_path, "md5lint.toml", '[severity]\ndegenerate-triangle = "warning"\n')
    r = md5lint("check", "--format", "json", "tri.md5mesh", cwd=tmp_path)
    sev = {d["rule"]: d["severity"] for f in json.loads(r.stdout)["files"] for d in f["diagnostics"]}
    assert sev["degenerate-triangle"] == "warning" and r.returncode == 0
    write(tmp_path, "md5lint.toml", 'fail-on = "warning"\n[severity]\ndegenerate-triangle = "warning"\n')
    assert md5lint("check", "tri.md5mesh", cwd=tmp_path).returncode == 1
    # the command line beats the file
    assert md5lint("check", "--fail-on", "error", "tri.md5mesh", cwd=tmp_path).returncode == 0


def test_extend_select_and_cli_select_override(tmp_path):
    write(tmp_path, "md5lint.toml", 'select = ["degenerate-triangle"]\n')
    write(tmp_path, "box.md5mesh", MESH_BAD)
    assert md5lint("check", "box.md5mesh", cwd=tmp_path).returncode == 0
    assert md5lint("check", "--extend-select", "MD4", "box.md5mesh", cwd=tmp_path).returncode == 1
    assert md5lint("check", "--select", "ALL", "box.md5mesh", cwd=tmp_path).returncode == 1
    write(tmp_path, "md5lint.toml", 'select = ["degenerate-triangle"]\nextend-select = ["MD4"]\n')
    assert md5lint("check", "box.md5mesh", cwd=tmp_path).returncode == 1


def test_max_diagnostics_per_file_keeps_errors_and_exact_counts(tmp_path):
    # 30 degenerate triangles (info) and one out-of-range weight joint (error) at the end
    tris = "\n".join(f"\ttri {i} 0 0 1" for i in range(30))
    mesh = MESH_BAD.replace("\tnumtris 1\n\ttri 0 0 1 2", f"\tnumtris 30\n{tris}")
    write(tmp_path, "many.md5mesh", mesh)
    write(tmp_path, "md5lint.toml", "max-diagnostics-per-file = 3\n")
    r = md5lint("check", "--format", "json", "many.md5mesh", cwd=tmp_path)
    f = json.loads(r.stdout)["files"][0]
    assert len(f["diagnostics"]) == 3 and f["truncated"] is True
    assert any(d["severity"] == "error" for d in f["diagnostics"])
    assert f["omitted"].get("info", 0) >= 28
    assert r.returncode == 1
    r = md5lint("check", "--max-diagnostics-per-file", "0", "--format", "json", "many.md5mesh", cwd=tmp_path)
    assert json.loads(r.stdout)["files"][0]["truncated"] is False


def test_show_settings_prints_source_and_resolved_values(tmp_path):
    cfg = write(tmp_path, "pyproject.toml", '[tool.md5lint]\nignore = ["MD4"]\nfail-on = "warning"\n')
    write(tmp_path, "m/box.md5mesh", MESH_OK)
    r = md5lint("check", "--show-settings", "m/box.md5mesh", cwd=tmp_path)
    assert r.returncode == 0
    assert str(cfg) in r.stdout
    assert '"fail-on"' not in r.stdout and "fail-on: \"warning\"" in r.stdout
    assert "ignore: [\"MD4\"]" in r.stdout and "enabled rules" in r.stdout
    r = md5lint("check", "--show-settings", "--isolated", "m/box.md5mesh", cwd=tmp_path)
    assert "defaults" in r.stdout


def test_settings_unit_discovery_cache(tmp_path):
    from app.config import Discovery
    write(tmp_path, "md5lint.toml", 'ignore = ["MD4"]\n')
    (tmp_path / "a/b").mkdir(parents=True)
    d = Discovery()
    s1 = d.for_path(tmp_path / "a/b/x.md5mesh")
    s2 = d.for_path(tmp_path / "a/y.md5mesh")
    assert s1 is s2 and s1.source == tmp_path / "md5lint.toml" and s1.ignore == ("MD4",)


def test_pairing_keys_in_show_settings_and_their_effect(tmp_path):
    from tests.generate import make_anim, make_mesh
    write(tmp_path, "md5lint.toml", 'disk-pairing = false\ndisk-bounds = true\n[pairs]\n"rig/a.md5mesh" = "anims/*.md5anim"\n')
    m = make_mesh(joints=4, verts=30, seed=1)
    (tmp_path / "rig").mkdir()
    (tmp_path / "anims").mkdir()
    (tmp_path / "rig" / "a.md5mesh").write_bytes(m.data)
    (tmp_path / "anims" / "walk.md5anim").write_bytes(make_anim(m, frames=3).data)
    r = md5lint("check", "--show-settings", "anims/walk.md5anim", cwd=tmp_path)
    assert 'disk-pairing: false' in r.stdout and 'disk-bounds: true' in r.stdout
    assert 'pairs: {"rig/a.md5mesh": ["anims/*.md5anim"]}' in r.stdout
    # disk pairing off: the mapping still pairs the files that are given
    r = md5lint("check", "--format", "json", "anims/walk.md5anim", "rig/a.md5mesh", cwd=tmp_path)
    files = {f["path"]: f for f in json.loads(r.stdout)["files"]}
    assert (files["anims/walk.md5anim"]["paired_mesh"], files["anims/walk.md5anim"]["pairing"]) == \
        ("rig/a.md5mesh", "config")
    r = md5lint("check", "--format", "json", "anims/walk.md5anim", cwd=tmp_path)
    assert json.loads(r.stdout)["files"][0]["pairing"] is None
    write(tmp_path, "md5lint.toml", '[pairs]\n"rig/a.md5mesh" = "anims/*.md5anim"\n')
    r = md5lint("check", "--format", "json", "anims/walk.md5anim", cwd=tmp_path)
    assert json.loads(r.stdout)["files"][0]["pairing"] == "config"
