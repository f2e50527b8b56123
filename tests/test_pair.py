"""Cross-file rules (rules/pair) and pairing (app/pairing.py): generated pairs, the corpus pairs,
.def model decls and the pairing heuristics."""
from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

from tests.helpers import InputFile, check_files
from rules.context import LintContext
from rules.pair import bounds_do_not_contain_mesh as bounds_rule
from schemas.reader import read
from tests.conftest import GEN_MD5

PAIR_CODES = ("MD6",)


def gen(tmp_path, name="m", verts=300, joints=12, frames=12, seed=3, k=3):
    if not GEN_MD5.is_file():
        pytest.skip(f"gen_md5.py not found at {GEN_MD5}")
    mesh, anim = tmp_path / f"{name}.md5mesh", tmp_path / f"{name}_run.md5anim"
    subprocess.run([sys.executable, str(GEN_MD5), "mesh", "--joints", str(joints), "--verts", str(verts),
                    "--weights-per-vert", str(k), "--vary-weights", "--seed", str(seed), "-o", str(mesh)],
                   check=True, capture_output=True)
    subprocess.run([sys.executable, str(GEN_MD5), "anim", "--mesh", str(mesh), "--frames", str(frames),
                    "--seed", str(seed), "-o", str(anim)], check=True, capture_output=True)
    return mesh, anim


def files(*paths):
    return [InputFile(str(p), p.read_bytes()) for p in paths]


def pair_diags(report):
    return [d for d in report.diagnostics if d.code.startswith(PAIR_CODES)]


def by_name(reports, suffix):
    (r,) = [r for r in reports if r.path.endswith(suffix)]
    return r


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_generated_pairs_pass(tmp_path, seed):
    mesh, anim = gen(tmp_path, seed=seed, verts=200 + 150 * seed, frames=10 + 5 * seed)
    reports = check_files(files(mesh, anim))
    a = by_name(reports, ".md5anim")
    assert a.paired_mesh == str(mesh) and a.pairing == "folder"
    assert pair_diags(a) == []
    assert [d for d in a.diagnostics if d.severity == "error"] == []


def _shrink(anim_text: str, frame: int, field: int, by: float) -> str:
    lines = anim_text.split("\n")
    start = lines.index("bounds {") + 1
    nums = re.findall(r"-?[0-9.]+", lines[start + frame])
    vals = [float(x) for x in nums]
    vals[field] += by if field < 3 else -by
    lines[start + frame] = "\t( {} {} {} ) ( {} {} {} )".format(*vals)
    return "\n".join(lines)


def test_shrunk_bounds_fire_at_that_frame(tmp_path):
    mesh, anim = gen(tmp_path, frames=15)
    text = anim.read_text()
    anim.write_text(_shrink(text, 7, 5, 2.5))            # maxz of frame 7 by 2.5 units
    (d,) = pair_diags(by_name(check_files(files(mesh, anim)), ".md5anim"))
    assert d.rule == "bounds-do-not-contain-mesh" and d.severity == "warning"
    assert d.path == "bounds[7].maxz"
    assert "At frame 7" in d.message and "+z" in d.message and "1 of 15 frames" in d.message
    amount = float(re.search(r"extends ([0-9.]+) units", d.message).group(1))
    assert 2.4 < amount < 2.51
    # within the tolerance: nothing
    anim.write_text(_shrink(text, 7, 0, 0.8))
    assert pair_diags(by_name(check_files(files(mesh, anim)), ".md5anim")) == []


def test_tolerance_option(tmp_path):
    mesh, anim = gen(tmp_path, frames=8)
    anim.write_text(_shrink(anim.read_text(), 3, 1, 0.5))
    cfg = {"options": {"bounds-do-not-contain-mesh": {"tolerance": 0.1}}}
    from rules.config import LintConfig
    (d,) = pair_diags(by_name(check_files(files(mesh, anim), LintConfig(**cfg)), ".md5anim"))
    assert d.path == "bounds[3].miny"


def test_fast_rule_agrees_with_naive_on_generated_pair(tmp_path):
    mesh, anim = gen(tmp_path, verts=900, frames=40, seed=5)
    text = anim.read_text()
    for f, field in ((3, 0), (17, 4), (30, 2)):
        text = _shrink(text, f, field, 1.0 + f / 10)
    m, a = read(mesh.read_bytes(), "md5mesh"), read(text.encode(), "md5anim")
    ctx = LintContext(a, mesh=m, mesh_path=str(mesh))
    fast = bounds_rule.excess(ctx, 1.0)
    naive = bounds_rule.excess(ctx, 1.0, naive=True)
    assert np.flatnonzero((fast > 1).any(axis=1)).tolist() == [3, 17, 30]
    assert ((fast > 1) == (naive > 1)).all()
    assert np.allclose(fast[fast > 1], naive[naive > 1], atol=1e-9)


def test_skeleton_mismatches(tmp_path):
    mesh, anim = gen(tmp_path, joints=6, frames=4)
    text = anim.read_text()
    renamed = text.replace('"Body"', '"body"', 1)
    anim.write_text(renamed)
    (d,) = pair_diags(by_name(check_files(files(mesh, anim)), ".md5anim"))
    assert d.rule == "anim-joint-name-mismatch" and d.path == "hierarchy[1].name"
    assert "'body'" in d.message and "'Body'" in d.message and "only in case" in d.message
    # parent of the last joint changed (still a valid anim hierarchy: 0 <= parent < index)
    lines = text.split("\n")
    h = lines.index("hierarchy {")
    last = h + 6
    parts = lines[last].split()
    parts[1] = "0" if parts[1] != "0" else "1"
    lines[last] = "\t" + " ".join(parts)
    anim.write_text("\n".join(lines))
    (d,) = pair_diags(by_name(check_files(files(mesh, anim)), ".md5anim"))
    assert d.rule == "anim-joint-parent-mismatch" and d.path == "hierarchy[5].parent"


def test_joint_count_mismatch_and_explicit_mesh(tmp_path):
    m1, _ = gen(tmp_path, name="a", joints=5, frames=3)
    _, a2 = gen(tmp_path, name="b", joints=7, frames=3)
    reports = check_files(files(m1, a2), mesh=str(m1))
    a = by_name(reports, "b_run.md5anim")
    assert a.pairing == "explicit" and a.paired_mesh == str(m1)
    (d,) = pair_diags(a)
    assert d.rule == "anim-joint-count-mismatch" and d.path == "numJoints"
    assert "7 joints" in d.message and "a.md5mesh has 5" in d.message


def test_prefix_pairing_and_no_silent_pairing(tmp_path):
    gen(tmp_path, name="level0_body", joints=5, frames=3, seed=1)
    gen(tmp_path, name="level4_body", joints=6, frames=3, seed=2)
    (tmp_path / "level0_body_run.md5anim").rename(tmp_path / "level0_run.md5anim")
    (tmp_path / "level4_body_run.md5anim").rename(tmp_path / "level4_jump.md5anim")
    other = tmp_path / "other_walk.md5anim"
    other.write_bytes((tmp_path / "level0_run.md5anim").read_bytes())
    reports = check_files(files(*sorted(tmp_path.iterdir())))
    assert by_name(reports, "level0_run.md5anim").paired_mesh.endswith("level0_body.md5mesh")
    assert by_name(reports, "level4_jump.md5anim").paired_mesh.endswith("level4_body.md5mesh")
    assert {by_name(reports, n).pairing for n in ("level0_run.md5anim", "level4_jump.md5anim")} == {"prefix"}
    o = by_name(reports, "other_walk.md5anim")
    assert o.paired_mesh is None and o.pairing is None


def test_def_pairing_and_def_rules(tmp_path):
    base = tmp_path / "base"
    mdir = base / "models" / "md5" / "monsters" / "zfat"
    mdir.mkdir(parents=True)
    (base / "def").mkdir()
    good_mesh, good_anim = gen(mdir, name="zfat", joints=5, frames=3)
    other_mesh, _ = gen(mdir, name="other", joints=5, frames=3, seed=9)
    (mdir / "other_run.md5anim").unlink()
    deffile = base / "def" / "zfat.def"
    deffile.write_text(
        "entityDef monster_zfat { \"model\" \"monster_zfat\" }\n"
        "model monster_zfat {\n"
        "    mesh Models\\MD5\\monsters\\zfat\\ZFAT.md5mesh\n"
        "    anim run models/md5/monsters/zfat/zfat_run.md5anim\n"
        "    anim idle models/md5/monsters/zfat/zfat_idle.md5anim\n"
        "    anim pain models/md5/monsters/zfat/zfat_pain.MD5ANIM\n"
        "}\n"
        "model bad { mesh models/md5/monsters/zfat/zfat.md5 }\n")
    # the anim's folder has two meshes and the anim's name matches neither by the heuristics' rules
    # alone would be "prefix"; the decl wins
    reports = check_files(files(good_mesh, other_mesh, good_anim, deffile))
    a = by_name(reports, "zfat_run.md5anim")
    assert a.pairing == "def" and a.paired_mesh == str(good_mesh)
    d = by_name(reports, "zfat.def")
    assert d.kind == "def"
    got = sorted((x.rule, x.line) for x in d.diagnostics)
    assert got == [("def-anim-not-found", 5), ("invalid-def-anim-extension", 6), ("invalid-def-mesh-extension", 8)]
    assert all(x.severity == "warning" for x in d.diagnostics)
    # the .def is found on disk beside/above the inputs when it is not among them
    reports = check_files(files(good_mesh, other_mesh, good_anim))
    a = by_name(reports, "zfat_run.md5anim")
    assert a.pairing == "def" and a.paired_mesh == str(good_mesh)


def test_rest_style_inputs_never_touch_the_disk(tmp_path, monkeypatch):
    mesh, anim = gen(tmp_path, frames=3)
    monkeypatch.chdir(tmp_path)
    uploads = [InputFile("upload/x.md5mesh", mesh.read_bytes()), InputFile("upload/x_run.md5anim", anim.read_bytes()),
               InputFile("upload/x.def", b"model x { mesh models/x.md5mesh anim run models/x_run.md5anim "
                                         b"anim idle models/missing.md5anim }")]
    from app.disk import Disk
    monkeypatch.setattr(Disk, "document", lambda *a: pytest.fail("read the disk"))
    monkeypatch.setattr(Disk, "defs_near", lambda *a: pytest.fail("searched the disk"))
    monkeypatch.setattr("app.pairing.find_ci", lambda *a: pytest.fail("looked up a path"))
    reports = check_files(uploads)
    a = by_name(reports, "x_run.md5anim")
    assert a.pairing == "def" and a.paired_mesh == "upload/x.md5mesh"
    assert by_name(reports, "x.def").diagnostics == []     # not authoritative without the disk


# ------------------------------------------------------------------------------------------ corpus
BAD_PAIRS = [
    ("unvanquished-players/human_body.md5mesh", "unvanquished-players/human_idle.md5anim", "anim-joint-name-mismatch"),
    ("unvanquished-players/human_body.md5mesh", "unvanquished-players/human_blaster_delta.md5anim",
     "anim-joint-name-mismatch"),
    ("unvanquished-players/level4_body.md5mesh", "unvanquished-players/level4_die2.md5anim",
     "anim-joint-parent-mismatch"),
    ("unvanquished-players/level4_body.md5mesh", "unvanquished-players/level4_jump.md5anim",
     "anim-joint-parent-mismatch"),
    ("unvanquished-buildables/trapper.md5mesh", "unvanquished-buildables/trapper_pain.old-24joint.md5anim",
     "anim-joint-count-mismatch"),
    ("md5importer/body.md5mesh", "md5importer/walk.md5anim", "anim-joint-name-mismatch"),
    ("md5importer/head.md5mesh", "md5importer/walk.md5anim", None),
    ("md5importer/legs.md5mesh", "md5importer/walk.md5anim", None),
]


@pytest.mark.parametrize("mesh,anim,rule", BAD_PAIRS, ids=[b[1].split("/")[-1] + "-" + b[0].split("/")[-1]
                                                            for b in BAD_PAIRS])
def test_corpus_non_fitting_pairs(corpus_dir, mesh, anim, rule):
    reports = check_files(files(corpus_dir / mesh, corpus_dir / anim), mesh=str(corpus_dir / mesh))
    errs = {d.rule for d in pair_diags(by_name(reports, anim.split("/")[-1])) if d.severity == "error"}
    if rule is None:     # head/legs vs walk: a different skeleton (count or names)
        assert errs & {"anim-joint-count-mismatch", "anim-joint-name-mismatch"}
    else:
        assert rule in errs


KNOWN_BAD = {b[1].split("/")[-1] for b in BAD_PAIRS} | {"human_chaingun_delta.md5anim"}


def test_corpus_matching_pairs_have_no_cross_file_error(corpus_dir):
    paired = 0
    for folder in sorted(p for p in corpus_dir.iterdir() if p.is_dir()):
        inputs = sorted(p for p in folder.iterdir() if p.suffix in (".md5mesh", ".md5anim"))
        for r in check_files(files(*inputs)):
            if r.kind != "md5anim" or r.paired_mesh is None:
                continue
            paired += 1
            errs = [d for d in pair_diags(r) if d.severity == "error"]
            name = r.path.split("/")[-1]
            if name in KNOWN_BAD:
                assert errs, name
            else:
                assert errs == [], (name, r.paired_mesh, [d.message for d in errs])
    assert paired >= 40


def test_corpus_doom3_pairs_are_within_their_bounds(corpus_dir):
    """id's Maya exporter writes model-space bounds including root motion: zero findings."""
    for mesh, anims in (("nekro-md5viewer/zfat.md5mesh", ("zfat_idle1", "zfat_walk1", "zfat_initial")),
                        ("primuszp-md5viewer/cyberdemon.md5mesh", ("cyberdemon_sight", "cyberdemon_turret3")),
                        ("j-md5loader/pinky.md5mesh", ("pinky_run",))):
        m = corpus_dir / mesh
        for a in anims:
            p = m.parent / f"{a}.md5anim"
            r = by_name(check_files(files(m, p), mesh=str(m)), p.name)
            assert pair_diags(r) == [], (a, [d.message for d in pair_diags(r)])
