"""Cross-file rules (rules/pair) and pairing (app/pairing.py): generated pairs, the corpus pairs,
.def model decls, the pairing heuristics, [tool.md5lint.pairs] and the disk side of pairing.

Files are made by the project's own generator (tests/generate.py); only the corpus tests read
``../shared/corpus`` and skip without it."""
from __future__ import annotations

import os
import re

import numpy as np
import pytest

from tests.helpers import InputFile, check_files
from rules.context import LintContext
from rules.pair import bounds_do_not_contain_mesh as bounds_rule
from schemas.reader import read
from tests.generate import make_anim, make_def, make_mesh

PAIR_CODES = ("MD6",)


def gen(tmp_path, name="m", verts=300, joints=12, frames=12, seed=3, k=3):
    """NAME.md5mesh and NAME_run.md5anim (a valid pair) in ``tmp_path``."""
    os.makedirs(tmp_path, exist_ok=True)
    mesh, anim = tmp_path / f"{name}.md5mesh", tmp_path / f"{name}_run.md5anim"
    m = make_mesh(joints=joints, verts=verts, weights_per_vert=k, vary_weights=True, seed=seed)
    mesh.write_bytes(m.data)
    anim.write_bytes(make_anim(m, frames=frames, seed=seed).data)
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
    renamed = text.replace('"pelvis"', '"Pelvis"', 1)
    anim.write_text(renamed)
    (d,) = pair_diags(by_name(check_files(files(mesh, anim)), ".md5anim"))
    assert d.rule == "anim-joint-name-mismatch" and d.path == "hierarchy[1].name"
    assert "'Pelvis'" in d.message and "'pelvis'" in d.message and "only in case" in d.message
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


def test_rest_style_meshes_get_no_mesh_side(tmp_path, monkeypatch):
    mesh, anim = gen(tmp_path, frames=3)
    from app.disk import Disk
    monkeypatch.setattr(Disk, "anim_header", lambda *a: pytest.fail("read an anim on disk"))
    (r,) = check_files([InputFile(str(mesh), mesh.read_bytes())], disk=False)
    assert r.pairing is None and r.diagnostics == []


# ------------------------------------------------------------------------------- the disk side
def renamed_mesh(path, old="l_upperarm", new="L_UpperArm"):
    path.write_bytes(path.read_bytes().replace(f'"{old}"'.encode(), f'"{new}"'.encode()))


def test_anim_alone_pairs_with_its_mesh_on_disk(tmp_path):
    mesh, anim = gen(tmp_path, name="zfat", frames=4)
    (a,) = check_files(files(anim))
    assert (a.paired_mesh, a.pairing) == (str(mesh), "folder")
    assert pair_diags(a) == []
    renamed_mesh(mesh)
    (a,) = check_files(files(anim))
    (d,) = pair_diags(a)
    assert d.rule == "anim-joint-name-mismatch" and d.path == "hierarchy[9].name"


def test_folder_heuristics_count_meshes_on_disk_too(tmp_path):
    """An anim pairs the same way whether its mesh is given or not: the other mesh on disk makes
    the folder ambiguous, and the file-name prefix decides."""
    gen(tmp_path, name="level0_body", joints=5, frames=3, seed=1)
    level4, _ = gen(tmp_path, name="level4_body", joints=5, frames=3, seed=2)
    (tmp_path / "level4_body_run.md5anim").rename(tmp_path / "level4_jump.md5anim")
    reports = check_files(files(level4, tmp_path / "level4_jump.md5anim"))
    a = by_name(reports, "level4_jump.md5anim")
    assert (a.paired_mesh, a.pairing) == (str(level4), "prefix")
    (a,) = check_files(files(tmp_path / "level0_body_run.md5anim"))
    assert a.paired_mesh == str(tmp_path / "level0_body.md5mesh") and a.pairing == "prefix"


def test_config_pairs_win_over_the_heuristics(tmp_path, monkeypatch):
    mesh, anim = gen(tmp_path / "models", name="zfat", joints=6, frames=3)
    other, _ = gen(tmp_path / "rig", name="rig", joints=6, frames=3, seed=8)
    pairs = (("rig/rig.md5mesh", ("models/*.md5anim",)),)
    monkeypatch.chdir(tmp_path)     # a mesh found on disk is shown relative to the current folder
    (a,) = check_files(files(anim), pairs=pairs, root=str(tmp_path))
    assert (a.paired_mesh, a.pairing) == ("rig/rig.md5mesh", "config")
    # among the inputs only (no disk): the mapping still wins
    reports = check_files(files(mesh, other, anim), pairs=pairs, root=str(tmp_path), disk=False)
    a = by_name(reports, "zfat_run.md5anim")
    assert (a.paired_mesh, a.pairing) == (str(other), "config")


def test_config_glob_key_prefers_the_anims_folder(tmp_path):
    a_mesh, a_anim = gen(tmp_path / "a", name="x", joints=5, frames=3, seed=1)
    b_mesh, b_anim = gen(tmp_path / "b", name="y", joints=5, frames=3, seed=2)
    pairs = (("*/*.md5mesh", ("*/*.md5anim",)),)
    reports = check_files(files(a_mesh, b_mesh, a_anim, b_anim), pairs=pairs, root=str(tmp_path))
    assert by_name(reports, "x_run.md5anim").paired_mesh == str(a_mesh)
    assert by_name(reports, "y_run.md5anim").paired_mesh == str(b_mesh)
    assert {r.pairing for r in reports if r.kind == "md5anim"} == {"config"}


def test_mesh_alone_is_checked_against_its_anims_on_disk(tmp_path):
    mesh, anim = gen(tmp_path, name="zfat", joints=12, frames=4)
    m = make_mesh(joints=12, verts=300, weights_per_vert=3, seed=3)
    for k in range(3):
        (tmp_path / f"zfat_extra{k}.md5anim").write_bytes(make_anim(m, frames=3, seed=10 + k).data)
    (r,) = check_files(files(mesh))
    assert r.pairing.startswith("4 anims on disk: ") and "zfat_run.md5anim (folder)" in r.pairing
    assert pair_diags(r) == []
    renamed_mesh(mesh)
    (r,) = check_files(files(mesh))
    diags = pair_diags(r)
    assert [d.rule for d in diags] == ["mesh-breaks-anim-on-disk"] * 4
    assert {d.path for d in diags} == {"joints[9].name"}
    assert sorted(re.search(r"Anim (\S+) ", d.message).group(1) for d in diags) == sorted(
        str(p) for p in tmp_path.glob("*.md5anim"))
    # an anim among the inputs reports its own mismatch; the mesh does not report it again
    reports = check_files(files(mesh, anim))
    assert [d.rule for d in pair_diags(by_name(reports, "zfat_run.md5anim"))] == ["anim-joint-name-mismatch"]
    assert len(pair_diags(by_name(reports, "zfat.md5mesh"))) == 3


def test_mesh_side_count_and_parent_mismatches_are_located_in_the_mesh(tmp_path):
    mesh, anim = gen(tmp_path, name="m", joints=6, frames=3)
    text = anim.read_text()
    lines = text.split("\n")
    h = lines.index("hierarchy {")
    parts = lines[h + 6].split()
    parts[1] = "0"
    lines[h + 6] = "\t" + " ".join(parts)
    anim.write_text("\n".join(lines))
    (r,) = check_files(files(mesh))
    (d,) = pair_diags(r)
    assert d.rule == "mesh-breaks-anim-on-disk" and d.path == "joints[5].parent"
    assert "has parent 4 ('chest') here but 0 ('origin') in the anim" in d.message
    anim.write_bytes(make_anim(joints=7, frames=3, seed=3).data)
    (r,) = check_files(files(mesh))
    (d,) = pair_diags(r)
    assert d.path == "numJoints" and "this mesh has 6 joints but the anim has 7" in d.message
    assert d.line == 4


def test_mesh_side_reads_only_the_header_and_hierarchy(tmp_path):
    from app.disk import Disk
    mesh, anim = gen(tmp_path, name="m", joints=20, frames=300)
    disk = Disk()
    disk.add_roots([str(mesh)])
    doc = disk.anim_header(str(anim))
    assert len(doc.hierarchy) == 20 and doc.bounds is not None and len(doc.bounds) == 0
    assert disk.bytes_read < anim.stat().st_size / 4
    assert disk.anim_header(str(anim)) is doc and disk.bytes_read < anim.stat().st_size / 4   # cached
    whole = Disk(whole_anims=True)
    whole.add_roots([str(mesh)])
    assert len(whole.anim_header(str(anim)).bounds) == 300


@pytest.mark.parametrize("trick", ["comment", "name"])
def test_header_prefix_is_lexed_like_the_reader(tmp_path, trick):
    from app.disk import Disk
    mesh, anim = gen(tmp_path, name="m", joints=6, frames=3)
    text = anim.read_text()
    if trick == "comment":     # a brace in a comment does not close the hierarchy
        text = text.replace("\t// chest\n", "\t// } chest\n", 1)
    else:                      # nor does one in a joint name
        text = text.replace('"neck"', '"ne}ck"')
        mesh.write_text(mesh.read_text().replace('"neck"', '"ne}ck"'))
    anim.write_text(text)
    disk = Disk()
    disk.add_roots([str(mesh)])
    doc = disk.anim_header(str(anim))
    assert len(doc.hierarchy) == 6 and doc.hierarchy.names[5] == ("ne}ck" if trick == "name" else "neck")
    (r,) = check_files(files(mesh))
    assert r.pairing.startswith("1 anim on disk") and pair_diags(r) == []


def test_decl_paths_never_leave_the_project(tmp_path):
    from app.disk import find_ci
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "x.md5mesh").write_text("x")
    assert find_ci(str(tmp_path), "A/X.MD5MESH") == str(tmp_path / "a" / "x.md5mesh")
    assert find_ci(str(tmp_path / "a"), "../a/x.md5mesh") is None
    assert find_ci(str(tmp_path), "/a/x.md5mesh") == str(tmp_path / "a" / "x.md5mesh")   # relative, as decls are


def test_indexed_prefix_step_equals_scoring_every_mesh():
    """The folder index (O(name length * log meshes) per anim) picks exactly what scoring every mesh
    with _prefix_score picks: the unique best score above 0, else nothing."""
    import random
    from app.pairing import _Folder, _prefix_score, _Ref, _stem
    rng = random.Random(5)
    alphabet = "aB_-.1"

    def name(n):
        return "".join(rng.choice(alphabet) for _ in range(rng.randint(1, n)))
    for _ in range(400):
        refs = [_Ref(None, f"f/{st}.md5mesh", k) for k, st in enumerate(sorted({name(6) for _ in range(8)}))]
        folder = _Folder(refs)
        for _ in range(10):
            anim = f"f/{name(9)}.md5anim"
            scores = sorted(((_prefix_score(_stem(r.path), _stem(anim)), k) for k, r in enumerate(refs)), reverse=True)
            want = refs[scores[0][1]] if scores[0][0] > 0 and (len(refs) == 1 or scores[1][0] < scores[0][0]) else None
            assert folder.best_prefix(anim) == want, ([r.path for r in refs], anim)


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
