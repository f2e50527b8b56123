"""Baselines: keyed by file, rule and structural path (never lines), counts respected."""
from __future__ import annotations

import json

from tests.helpers import md5lint, write
from tests.seeds import MESH_BAD


def test_write_then_only_new_findings(tmp_path):
    write(tmp_path, "models/box.md5mesh", MESH_BAD)
    r = md5lint("check", "--write-baseline", "md5lint-baseline.json", "models", cwd=tmp_path)
    assert r.returncode == 1            # writing a baseline still reports this run's findings
    data = json.loads((tmp_path / "md5lint-baseline.json").read_text())
    assert data["md5lint-baseline"] == 1
    entry = next(e for e in data["entries"] if e["rule"] == "weight-joint-out-of-range")
    assert entry["file"] == "models/box.md5mesh" and entry["count"] == 1
    assert "line" not in entry and entry["path"].startswith("meshes[0].weights[1]")

    r = md5lint("check", "--baseline", "md5lint-baseline.json", "--format", "json", "models", cwd=tmp_path)
    f = json.loads(r.stdout)["files"][0]
    assert r.returncode == 0 and f["diagnostics"] == [] and f["suppressed"] >= 1


def test_line_shift_keeps_baseline_valid_and_new_defect_is_reported(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    md5lint("check", "--write-baseline", "base/bl.json", "box.md5mesh", cwd=tmp_path)
    assert (tmp_path / "base/bl.json").is_file()
    assert json.loads((tmp_path / "base/bl.json").read_text())["entries"][0]["file"] == "../box.md5mesh"
    # a re-export: comments added at the top shift every line
    shifted = "// exported again\n// by a tool\n" + MESH_BAD
    write(tmp_path, "box.md5mesh", shifted)
    r = md5lint("check", "--baseline", "base/bl.json", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 0, r.stdout
    # a new defect of the same rule on another weight is reported
    worse = shifted.replace("weight 2 0 1 ( 0 1 0 )", "weight 2 9 1 ( 0 1 0 )")
    write(tmp_path, "box.md5mesh", worse)
    r = md5lint("check", "--baseline", "base/bl.json", "--format", "json", "box.md5mesh", cwd=tmp_path)
    diags = json.loads(r.stdout)["files"][0]["diagnostics"]
    assert r.returncode == 1
    assert [d["path"].split(".joint")[0] for d in diags if d["rule"] == "weight-joint-out-of-range"] == \
        ["meshes[0].weights[2]"]


def test_bad_baseline_is_usage_error(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    assert md5lint("check", "--baseline", "missing.json", "box.md5mesh", cwd=tmp_path).returncode == 2
    write(tmp_path, "bl.json", '{"something": "else"}')
    r = md5lint("check", "--baseline", "bl.json", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 2 and "baseline" in r.stderr
