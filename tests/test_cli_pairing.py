"""The CLI pairs anims with meshes when folders are checked, and says so."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "app.cli", *args], cwd=cwd, capture_output=True, text=True)


def test_folder_check_pairs_and_runs_pair_rules():
    p = run("check", "examples", "--format", "json")
    assert p.returncode == 1, p.stderr
    files = {f["path"].replace("\\", "/"): f for f in json.loads(p.stdout)["files"]}
    door = files["examples/valid/door_open.md5anim"]
    assert (door["paired_mesh"], door["pairing"]) == ("examples/valid/door.md5mesh", "folder")
    assert door["diagnostics"] == []
    crate = files["examples/broken/crate_spin.md5anim"]
    assert crate["paired_mesh"] == "examples/broken/crate.md5mesh" and crate["pairing"] == "prefix"
    rules = {d["rule"] for d in crate["diagnostics"]}
    assert {"anim-joint-name-mismatch", "anim-joint-parent-mismatch"} <= rules


def test_text_output_names_the_mesh_of_every_anim():
    p = run("check", "examples", "--format", "concise")
    assert "examples/valid/door_open.md5anim: checked against examples/valid/door.md5mesh (folder)" in p.stdout


def test_same_pairing_in_parallel(tmp_path):
    a = run("check", "examples", "--format", "json", "--jobs", "1")
    b = run("check", "examples", "--format", "json", "--jobs", "2")
    assert a.stdout == b.stdout
