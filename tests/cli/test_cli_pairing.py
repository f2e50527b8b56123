"""The CLI pairs anims with meshes when folders are checked, and says so."""
from __future__ import annotations

import json

from tests.helpers import md5lint
from tests.paths import ROOT


def run(*args, cwd=ROOT):
    return md5lint(*args, cwd=cwd)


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


def test_an_anim_alone_is_paired_with_its_mesh_on_disk():
    p = run("check", "examples/valid/door_open.md5anim", "--format", "json")
    assert p.returncode == 0, p.stderr
    (f,) = json.loads(p.stdout)["files"]
    assert (f["paired_mesh"], f["pairing"]) == ("examples/valid/door.md5mesh", "folder")
    p = run("check", "examples/valid/door_open.md5anim")
    assert "door_open.md5anim: checked against examples/valid/door.md5mesh (folder, found on disk)" in p.stdout
    p = run("check", "--no-disk-pairing", "examples/valid/door_open.md5anim", "--format", "json")
    assert json.loads(p.stdout)["files"][0]["pairing"] is None


def test_a_mesh_alone_is_checked_against_its_anims_on_disk():
    p = run("check", "examples/broken/crate.md5mesh", "--format", "json")
    (f,) = json.loads(p.stdout)["files"]
    assert f["pairing"] == "1 anim on disk: examples/broken/crate_spin.md5anim (prefix)"
    assert "mesh-breaks-anim-on-disk" in {d["rule"] for d in f["diagnostics"]}
    p = run("check", "examples/valid/door.md5mesh", "--format", "concise")
    assert p.returncode == 0
    assert "examples/valid/door.md5mesh: checked against 1 anim on disk: examples/valid/door_open.md5anim (folder)" \
        in p.stdout
