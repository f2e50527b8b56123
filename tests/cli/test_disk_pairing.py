"""Pairing on disk, as the README describes it (issue #10 item 1): one test per documented case, with
real files made by tests.generate in tmp_path and the CLI run in-process.

README, "Which mesh an anim is checked against": explicit, config, def (searched upward to the
project root), folder, prefix; meshes on disk count like given ones; a mesh given alone is checked
against the anims on disk that pair with it (MD605, one per broken anim, on the mesh); only their
header and hierarchy are read, each file once; --disk-bounds / disk-bounds adds MD606;
--no-disk-pairing / disk-pairing = false turn the disk off."""
from __future__ import annotations

import json
import os
import re

import pytest

from app.cli import main
from tests.generate import make_anim, make_def, make_mesh


@pytest.fixture
def cli(monkeypatch, capsys):
    """Run ``md5lint check ARGS`` in-process in a folder: (exit code, stdout, stderr)."""
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)

    def run(cwd, *args):
        monkeypatch.chdir(cwd)
        code = main(["check", *map(str, args)])
        out = capsys.readouterr()
        return code, out.out, out.err
    return run


def project(tmp_path):
    """A checkout: the project root is the folder holding .git."""
    (tmp_path / ".git").mkdir(parents=True)
    return tmp_path


def write(path, data: bytes):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


def skeleton(joints=12, seed=1, verts=200):
    return make_mesh(joints=joints, verts=verts, seed=seed)


def rename(path, old=b'"l_upperarm"', new=b'"L_UpperArm"'):
    path.write_bytes(path.read_bytes().replace(old, new))


def files_of(stdout):
    return {f["path"]: f for f in json.loads(stdout)["files"]}


def rules_of(report):
    return [d["rule"] for d in report["diagnostics"]]


# ---- an anim alone finds its mesh on disk ------------------------------------------------------

def test_folder_anim_alone_finds_the_only_mesh_beside_it(tmp_path, cli):
    root = project(tmp_path)
    m = skeleton()
    write(root / "zfat" / "zfat.md5mesh", m.data)
    write(root / "zfat" / "zfat_walk1.md5anim", make_anim(m, frames=4, seed=2).data)
    code, out, _ = cli(root, "zfat/zfat_walk1.md5anim")
    assert code == 0
    assert "zfat/zfat_walk1.md5anim: checked against zfat/zfat.md5mesh (folder, found on disk)" in out
    code, out, _ = cli(root, "--format", "json", "zfat/zfat_walk1.md5anim")
    (a,) = files_of(out).values()
    assert (a["paired_mesh"], a["pairing"]) == ("zfat/zfat.md5mesh", "folder")


def test_anim_alone_fails_on_its_mesh_on_disk(tmp_path, cli):
    """The pre-commit case of issue #10: the anim alone is staged, its mesh on disk has other names."""
    root = project(tmp_path)
    m = skeleton()
    write(root / "human" / "human.md5mesh", m.data)
    write(root / "human" / "human_idle.md5anim", make_anim(m, frames=3).data)
    rename(root / "human" / "human.md5mesh")
    code, out, _ = cli(root, "--format", "concise", "human/human_idle.md5anim")
    assert code == 1
    assert re.search(r"human/human_idle\.md5anim:\d+:\d+: MD602 error: .*'l_upperarm' in the anim but "
                     r"'L_UpperArm' in human\.md5mesh", out)


def test_prefix_picks_among_the_meshes_on_disk_and_a_tie_pairs_nothing(tmp_path, cli):
    root = project(tmp_path)
    body, head = skeleton(seed=1), skeleton(joints=5, seed=2)
    write(root / "m" / "level0_body.md5mesh", body.data)
    write(root / "m" / "level0_head.md5mesh", head.data)
    write(root / "m" / "level0_body_run.md5anim", make_anim(body, frames=3).data)
    write(root / "m" / "other_walk.md5anim", make_anim(body, frames=3).data)
    code, out, _ = cli(root, "--format", "json", "m/level0_body_run.md5anim", "m/other_walk.md5anim")
    got = files_of(out)
    assert (got["m/level0_body_run.md5anim"]["paired_mesh"], got["m/level0_body_run.md5anim"]["pairing"]) == \
        ("m/level0_body.md5mesh", "prefix")
    assert got["m/other_walk.md5anim"]["paired_mesh"] is None and code == 0
    code, out, _ = cli(root, "m/other_walk.md5anim")
    assert "m/other_walk.md5anim: not checked against a mesh (none found" in out


def test_def_is_searched_upward_to_the_project_root(tmp_path, cli):
    """A Doom 3 tree: base/def/*.def names the mesh and the anims by paths relative to base/."""
    root = project(tmp_path / "checkout")
    base = root / "base"
    folder = base / "models" / "md5" / "monsters" / "zfat"
    m, other = skeleton(seed=1), skeleton(seed=7)
    write(folder / "zfat.md5mesh", m.data)
    write(folder / "fat_walk.md5anim", make_anim(m, frames=3).data)      # no prefix: only the decl pairs it
    write(folder / "imp.md5mesh", other.data)
    write(base / "def" / "zfat.def", make_def([("monster_zfat", "models/md5/monsters/zfat/zfat.md5mesh",
                                                [("walk", "models/md5/monsters/zfat/fat_walk.md5anim")])]))
    code, out, _ = cli(root, "--format", "json", "base/models/md5/monsters/zfat/fat_walk.md5anim")
    (a,) = files_of(out).values()
    assert (a["paired_mesh"], a["pairing"]) == ("base/models/md5/monsters/zfat/zfat.md5mesh", "def")
    # a .def above the project root is not the project's: not searched
    (base / "def" / "zfat.def").rename(tmp_path / "zfat.def")
    code, out, _ = cli(root, "--format", "json", "base/models/md5/monsters/zfat/fat_walk.md5anim")
    (a,) = files_of(out).values()
    assert a["pairing"] is None


def test_config_pairs_win_over_every_heuristic(tmp_path, cli):
    root = project(tmp_path)
    rig, local = skeleton(seed=1), skeleton(seed=5)
    write(root / "rigs" / "marine.md5mesh", rig.data)
    write(root / "anims" / "marine" / "local.md5mesh", local.data)          # the folder heuristic's pick
    write(root / "anims" / "marine" / "run.md5anim", make_anim(rig, frames=3).data)
    (root / "pyproject.toml").write_text('[tool.md5lint.pairs]\n"rigs/marine.md5mesh" = ["anims/marine/*.md5anim"]\n')
    code, out, _ = cli(root, "--format", "json", "anims/marine/run.md5anim")
    (a,) = files_of(out).values()
    assert (a["paired_mesh"], a["pairing"]) == ("rigs/marine.md5mesh", "config") and a["diagnostics"] == []
    assert code == 0
    # and the mesh alone is checked against the anims its entry names
    rename(root / "rigs" / "marine.md5mesh")
    code, out, _ = cli(root, "--format", "json", "rigs/marine.md5mesh")
    (r,) = files_of(out).values()
    assert code == 1 and rules_of(r) == ["mesh-breaks-anim-on-disk"]
    assert r["pairing"] == "1 anim on disk: anims/marine/run.md5anim (config)"


def test_explicit_mesh_wins(tmp_path, cli):
    root = project(tmp_path)
    m, other = skeleton(seed=1), skeleton(seed=6)
    write(root / "a" / "zfat.md5mesh", m.data)
    write(root / "a" / "zfat_idle.md5anim", make_anim(m, frames=3).data)
    write(root / "b" / "other.md5mesh", other.data)
    code, out, _ = cli(root, "--format", "json", "--mesh", "b/other.md5mesh", "a/zfat_idle.md5anim")
    a = files_of(out)["a/zfat_idle.md5anim"]
    assert (a["paired_mesh"], a["pairing"]) == ("b/other.md5mesh", "explicit")


# ---- a mesh alone is checked against the anims on disk -----------------------------------------

def test_changed_skeleton_fails_on_the_mesh_once_per_anim_on_disk(tmp_path, cli):
    root = project(tmp_path)
    m = skeleton(joints=24)
    write(root / "zfat" / "zfat.md5mesh", m.data)
    anims = [write(root / "zfat" / f"zfat_{k:02d}.md5anim", make_anim(m, frames=5, seed=k).data) for k in range(12)]
    code, out, _ = cli(root, "zfat/zfat.md5mesh")
    assert code == 0 and "zfat/zfat.md5mesh: checked against 12 anims on disk: zfat/zfat_00.md5anim (folder)" in out
    rename(root / "zfat" / "zfat.md5mesh")
    code, out, _ = cli(root, "--format", "concise", "zfat/zfat.md5mesh")
    assert code == 1
    lines = [s for s in out.splitlines() if "MD605" in s]
    assert len(lines) == 12                      # one per broken anim, never folded
    for p, line in zip(anims, lines):
        rel = f"zfat/{p.name}"
        assert line.startswith("zfat/zfat.md5mesh:") and f"Anim {rel} (on disk, paired by folder)" in line
        assert "joint 9 is 'L_UpperArm' here but 'l_upperarm' in the anim" in line
    code, out, _ = cli(root, "--format", "json", "zfat/zfat.md5mesh")
    (r,) = files_of(out).values()
    assert {d["path"] for d in r["diagnostics"]} == {"joints[9].name"} and r["pairing"].startswith("12 anims on disk")


def test_anims_given_with_the_mesh_are_reported_once(tmp_path, cli):
    root = project(tmp_path)
    m = skeleton()
    write(root / "z" / "z.md5mesh", m.data)
    for k in range(3):
        write(root / "z" / f"z_{k}.md5anim", make_anim(m, frames=3, seed=k).data)
    rename(root / "z" / "z.md5mesh")
    code, out, _ = cli(root, "--format", "json", "z/z.md5mesh", "z/z_0.md5anim")
    got = files_of(out)
    assert rules_of(got["z/z_0.md5anim"]) == ["anim-joint-name-mismatch"]
    assert rules_of(got["z/z.md5mesh"]) == ["mesh-breaks-anim-on-disk"] * 2
    assert "z/z_0.md5anim" not in got["z/z.md5mesh"]["pairing"]
    # a whole-folder run: every anim reports itself, the mesh side has nothing left on disk
    code, out, _ = cli(root, "--format", "json", "z")
    got = files_of(out)
    assert rules_of(got["z/z.md5mesh"]) == [] and got["z/z.md5mesh"]["pairing"] is None
    assert all(rules_of(got[f"z/z_{k}.md5anim"]) == ["anim-joint-name-mismatch"] for k in range(3))


def test_anims_that_pair_with_another_mesh_are_not_checked_against_this_one(tmp_path, cli):
    root = project(tmp_path)
    a, b = skeleton(seed=1), skeleton(joints=5, seed=2)
    write(root / "m" / "level0_body.md5mesh", a.data)
    write(root / "m" / "level4_body.md5mesh", b.data)
    write(root / "m" / "level0_run.md5anim", make_anim(a, frames=3).data)
    write(root / "m" / "level4_jump.md5anim", make_anim(b, frames=3).data)
    code, out, _ = cli(root, "--format", "json", "m/level0_body.md5mesh")
    (r,) = files_of(out).values()
    assert code == 0 and r["pairing"] == "1 anim on disk: m/level0_run.md5anim (prefix)"


def test_disk_reads_are_cheap_and_once(tmp_path, cli, monkeypatch):
    """The mesh side reads each anim's header and hierarchy only, each file at most once."""
    import app.disk as disk
    root = project(tmp_path)
    m = skeleton(joints=40, verts=400)
    write(root / "z" / "z.md5mesh", m.data)
    for k in range(12):
        write(root / "z" / f"z_{k:02d}.md5anim", make_anim(m, frames=120, seed=k).data)
    opened: list[str] = []
    real_open = disk.open_regular

    def spy(path, limit=None):
        opened.append(os.path.basename(path))
        return real_open(path, limit)
    monkeypatch.setattr(disk, "open_regular", spy)
    totals: list[int] = []
    real_init = disk.Disk.__init__

    def keep(self, **kw):
        real_init(self, **kw)
        totals.append(self)
    monkeypatch.setattr(disk.Disk, "__init__", keep)
    code, out, _ = cli(root, "z/z.md5mesh")
    assert code == 0 and "12 anims on disk" in out
    anims = [n for n in opened if n.endswith(".md5anim")]
    assert sorted(anims) == sorted(set(anims)) and len(anims) == 12
    whole = sum(p.stat().st_size for p in (root / "z").glob("*.md5anim"))
    assert sum(d.bytes_read for d in totals) < whole / 10


def test_disk_bounds_checks_the_mesh_against_the_anims_bounds(tmp_path, cli):
    root = project(tmp_path)
    m = skeleton()
    write(root / "z" / "z.md5mesh", m.data)
    write(root / "z" / "z_idle.md5anim", make_anim(m, frames=6, seed=3, bounds="joints", margin=0.0).data)
    code, out, _ = cli(root, "--format", "json", "z/z.md5mesh")
    assert rules_of(files_of(out)["z/z.md5mesh"]) == []          # off by default: headers only
    code, out, _ = cli(root, "--format", "json", "--disk-bounds", "z/z.md5mesh")
    (d,) = files_of(out)["z/z.md5mesh"]["diagnostics"]
    assert d["rule"] == "mesh-outside-anim-bounds-on-disk" and d["severity"] == "warning"
    assert "z/z_idle.md5anim" in d["message"]
    (root / "md5lint.toml").write_text("disk-bounds = true\n")
    code, out, _ = cli(root, "--format", "json", "z/z.md5mesh")
    assert rules_of(files_of(out)["z/z.md5mesh"]) == ["mesh-outside-anim-bounds-on-disk"]


@pytest.mark.parametrize("how", ["flag", "config"])
def test_disk_pairing_can_be_turned_off(tmp_path, cli, how):
    root = project(tmp_path)
    m = skeleton()
    write(root / "z" / "z.md5mesh", m.data)
    write(root / "z" / "z_idle.md5anim", make_anim(m, frames=3).data)
    rename(root / "z" / "z.md5mesh")
    args = ["--no-disk-pairing"] if how == "flag" else []
    if how == "config":
        (root / "md5lint.toml").write_text("disk-pairing = false\n")
    code, out, _ = cli(root, *args, "z/z_idle.md5anim")
    assert code == 0 and "z/z_idle.md5anim: not checked against a mesh" in out
    code, out, _ = cli(root, *args, "--format", "json", "z/z.md5mesh")
    (r,) = files_of(out).values()
    assert code == 0 and r["pairing"] is None and r["diagnostics"] == []


def test_output_does_not_depend_on_jobs_with_cross_folder_pairs(tmp_path, cli):
    """A .def on disk pairs folders that are checked as separate groups: the groups merge, so the anim
    is checked against the given mesh and the mesh side does not report it again, for any --jobs."""
    root = project(tmp_path)
    base = root / "base"
    m = skeleton()
    write(base / "models" / "rig" / "marine.md5mesh", m.data)
    decl = []
    for k in range(18):
        write(base / "models" / "anims" / f"a{k:02d}.md5anim", make_anim(m, frames=3, seed=k).data)
        decl.append((f"anim{k:02d}", f"models/anims/a{k:02d}.md5anim"))
    write(base / "def" / "marine.def", make_def([("marine", "models/rig/marine.md5mesh", decl)]))
    rename(base / "models" / "rig" / "marine.md5mesh")
    outs = []
    for jobs in ("1", "2"):
        code, out, _ = cli(root, "--format", "json", "--jobs", jobs, "base/models")
        assert code == 1
        outs.append(out)
    assert outs[0] == outs[1]
    got = files_of(outs[0])
    mesh = got["base/models/rig/marine.md5mesh"]
    assert rules_of(mesh) == [] and mesh["pairing"] is None
    assert all(rules_of(got[f"base/models/anims/a{k:02d}.md5anim"]) == ["anim-joint-name-mismatch"] for k in range(18))
    assert {got[f"base/models/anims/a{k:02d}.md5anim"]["pairing"] for k in range(18)} == {"def"}


# ---- the remaining documented details ------------------------------------------------------------

def test_config_glob_keys_and_fallthrough(tmp_path, cli):
    """A key matching several meshes picks the one in the anim's folder; an entry that does not decide
    falls through to the next entry, then to the .def and folder steps."""
    root = project(tmp_path)
    a, b = skeleton(seed=1), skeleton(seed=2)
    write(root / "chars" / "a" / "a_body.md5mesh", a.data)
    write(root / "chars" / "b" / "b_body.md5mesh", b.data)
    write(root / "chars" / "a" / "idle.md5anim", make_anim(a, frames=3).data)
    write(root / "chars" / "b" / "idle.md5anim", make_anim(b, frames=3).data)
    write(root / "loose" / "walk.md5anim", make_anim(a, frames=3).data)
    write(root / "loose" / "only.md5mesh", a.data)
    (root / "md5lint.toml").write_text('[pairs]\n"chars/*/*.md5mesh" = ["*.md5anim"]\n')
    code, out, _ = cli(root, "--format", "json", "chars/a/idle.md5anim", "chars/b/idle.md5anim",
                       "loose/walk.md5anim")
    got = files_of(out)
    assert (got["chars/a/idle.md5anim"]["paired_mesh"], got["chars/a/idle.md5anim"]["pairing"]) == \
        ("chars/a/a_body.md5mesh", "config")
    assert got["chars/b/idle.md5anim"]["paired_mesh"] == "chars/b/b_body.md5mesh"
    # `*.md5anim` (no '/') matches loose/walk.md5anim by name, but neither mesh is in its folder
    assert (got["loose/walk.md5anim"]["paired_mesh"], got["loose/walk.md5anim"]["pairing"]) == \
        ("loose/only.md5mesh", "folder")


def test_def_paths_are_matched_like_the_engine_does(tmp_path, cli):
    r"""'\' is '/', case does not matter, '..' never resolves."""
    root = project(tmp_path)
    m = skeleton()
    write(root / "base" / "models" / "Zfat" / "zfat.md5mesh", m.data)
    write(root / "base" / "models" / "Zfat" / "fat_walk.md5anim", make_anim(m, frames=3).data)
    write(root / "base" / "models" / "Zfat" / "other.md5mesh", skeleton(seed=4).data)
    write(root / "base" / "def" / "z.def",
          b"model z {\n\tmesh Models\\ZFAT\\ZFAT.md5mesh\n\tanim walk models/zfat/FAT_WALK.md5anim\n}\n")
    code, out, _ = cli(root, "--format", "json", "base/models/Zfat/fat_walk.md5anim")
    (a,) = files_of(out).values()
    assert (a["paired_mesh"], a["pairing"]) == ("base/models/Zfat/zfat.md5mesh", "def")
    write(root / "base" / "def" / "z.def",
          b"model z {\n\tmesh ../base/models/zfat/zfat.md5mesh\n\tanim walk models/zfat/fat_walk.md5anim\n}\n")
    code, out, _ = cli(root, "--format", "json", "base/models/Zfat/fat_walk.md5anim")
    assert next(iter(files_of(out).values()))["pairing"] is None


def test_project_root_without_git(tmp_path, cli):
    """No .git: the folder of a configuration file is the project root; without one, 6 levels up."""
    deep = tmp_path / "p" / "a" / "b" / "c" / "d" / "e" / "f" / "g"
    m = skeleton()
    write(deep / "fat_walk.md5anim", make_anim(m, frames=3).data)
    write(deep / "zfat.md5mesh", m.data)
    write(deep / "other.md5mesh", skeleton(seed=4).data)

    def decl(base):
        return make_def([("z", f"{base}/zfat.md5mesh", [("walk", f"{base}/fat_walk.md5anim")])])

    def pairing():
        code, out, _ = cli(tmp_path, "--format", "json", deep / "fat_walk.md5anim")
        return next(iter(files_of(out).values()))["pairing"]
    write(tmp_path / "p" / "a" / "def" / "z.def", decl("b/c/d/e/f/g"))    # 6 levels above the anim's folder
    assert pairing() == "def"
    (tmp_path / "p" / "a" / "def" / "z.def").unlink()
    write(tmp_path / "p" / "def" / "z.def", decl("a/b/c/d/e/f/g"))        # 7 levels above: not searched
    assert pairing() is None
    (tmp_path / "p" / "pyproject.toml").write_text("[project]\nname = 'x'\n")   # now p is the project root
    assert pairing() == "def"


def test_mesh_side_finds_anims_listed_by_a_def_elsewhere(tmp_path, cli):
    root = project(tmp_path)
    m = skeleton()
    write(root / "base" / "models" / "rig" / "marine.md5mesh", m.data)
    write(root / "base" / "models" / "anims" / "run.md5anim", make_anim(m, frames=3).data)
    write(root / "base" / "def" / "marine.def",
          make_def([("marine", "models/rig/marine.md5mesh", [("run", "models/anims/run.md5anim")])]))
    rename(root / "base" / "models" / "rig" / "marine.md5mesh")
    code, out, _ = cli(root, "--format", "json", "base/models/rig/marine.md5mesh")
    (r,) = files_of(out).values()
    assert code == 1 and r["pairing"] == "1 anim on disk: base/models/anims/run.md5anim (def)"
    (d,) = r["diagnostics"]
    assert d["code"] == "MD605" and "Anim base/models/anims/run.md5anim (on disk, paired by def)" in d["message"]


@pytest.mark.parametrize("change,path,words", [
    ("parent", "joints[5].parent", "has parent 4 ('chest') here but 0 ('origin') in the anim"),
    ("count", "numJoints", "this mesh has 12 joints but the anim has 13"),
])
def test_mesh_side_points_at_the_first_mismatch(tmp_path, cli, change, path, words):
    root = project(tmp_path)
    m = skeleton()
    write(root / "z" / "z.md5mesh", m.data)
    if change == "count":
        anim = make_anim(joints=13, frames=3, seed=1).data
    else:
        lines = make_anim(m, frames=3).data.decode().split("\n")
        h = lines.index("hierarchy {")
        parts = lines[h + 6].split()
        parts[1] = "0"
        lines[h + 6] = "\t" + " ".join(parts)
        anim = "\n".join(lines).encode()
    write(root / "z" / "z_idle.md5anim", anim)
    code, out, _ = cli(root, "--format", "json", "z/z.md5mesh")
    (d,) = files_of(out)["z/z.md5mesh"]["diagnostics"]
    assert code == 1 and d["code"] == "MD605" and d["path"] == path and words in d["message"]


def test_disk_reads_are_size_limited(tmp_path, cli, monkeypatch):
    import app.disk
    root = project(tmp_path)
    m = skeleton()
    write(root / "z" / "z.md5mesh", m.data)
    write(root / "z" / "z_idle.md5anim", make_anim(m, frames=3).data)
    monkeypatch.setattr(app.disk, "MAX_MODEL_BYTES", len(m.data) - 1)
    monkeypatch.setattr("app.pairing.MAX_MODEL_BYTES", len(m.data) - 1)
    code, out, _ = cli(root, "z/z_idle.md5anim")
    assert "z/z_idle.md5anim: not checked against a mesh" in out


def test_no_disk_pairing_keeps_the_configured_pairs(tmp_path, cli):
    root = project(tmp_path)
    m = skeleton()
    write(root / "rig" / "r.md5mesh", m.data)
    write(root / "anims" / "walk.md5anim", make_anim(m, frames=3).data)
    (root / "md5lint.toml").write_text('[pairs]\n"rig/r.md5mesh" = ["anims/*.md5anim"]\n')
    code, out, _ = cli(root, "--no-disk-pairing", "--format", "json", "anims/walk.md5anim", "rig/r.md5mesh")
    assert files_of(out)["anims/walk.md5anim"]["pairing"] == "config"
    code, out, _ = cli(root, "--no-disk-pairing", "--format", "json", "anims/walk.md5anim")
    assert files_of(out)["anims/walk.md5anim"]["pairing"] is None
