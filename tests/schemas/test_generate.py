"""tests/generate.py: the generated MD5 files are valid (md5lint reports nothing, pairs included), read
back exactly, are deterministic and fast; the generator's own skinning oracle is checked against a
brute-force one; the engine-frame bounds (root offset) are recorded against the current MD604."""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from schemas.reader import read
from tests import generate as g
from tests.generate import (SCALE, engine_pose, make_anim, make_camera, make_def, make_mesh, mesh_of_size,
                            anim_of_size, parse_mesh, skin_frames, write_pair)
from tests.paths import ROOT


# ------------------------------------------------------------------------------------ md5lint access
def _check(files: list[tuple[str, bytes]], disk: bool = False):
    """FileReports of md5lint with default settings for files checked together (so pairs pair).
    app/ is being restructured: use whichever entry point exists."""
    try:
        from app.pipeline import InputFile, check
        from app.plan import Plan
        from rules.engine import resolve
    except ImportError:
        from app.service import InputFile, check_files
        return check_files([InputFile(p, d) for p, d in files], disk=disk)
    return check(Plan(rc=resolve(None), disk=disk), [InputFile(p, d) for p, d in files])


def _diags(reports) -> list[tuple[str, str, str]]:
    return [(os.path.basename(r.path), d.code, f"{d.rule}: {d.message}") for r in reports for d in r.diagnostics]


def _pair(mesh, anim, folder="/gen/pair", name="gen"):
    reports = _check([(f"{folder}/{name}.md5mesh", mesh.data), (f"{folder}/{name}_idle.md5anim", anim.data)])
    assert reports[1].paired_mesh is not None, "the anim was not paired, so MD6xx did not run"
    return reports


def _codes(reports) -> set[str]:
    return {d.code for r in reports for d in r.diagnostics}


# --------------------------------------------------------------------------------------------- numbers
def test_number_format_is_the_maya_style_and_parses_back_exactly():
    rng = np.random.default_rng(7)
    q = np.concatenate([rng.integers(-9 * 10 ** 15, 9 * 10 ** 15, 20000), rng.integers(-10 ** 11, 10 ** 11, 20000),
                        [0, 1, -1, 10, -10, SCALE, -SCALE, SCALE // 2, 10 ** 5, 99999, 123456789012345]])
    text = g._render(q.size, [g._Num(q), b"\n"]).decode().split()
    assert text == [g.format_number(x) for x in q]
    assert text[-11:] == ["0", "0.0000000001", "-0.0000000001", "0.000000001", "-0.000000001", "1", "-1",
                          "0.5", "0.00001", "0.0000099999", "12345.6789012345"]
    for t in text:
        assert t != "-0" and not t.endswith(".") and ("." not in t or not t.endswith("0"))
    # the printed decimal parses to exactly the float the generator uses
    assert [float(t) for t in text] == g._v(q).tolist()
    ints = np.array([0, -1, 7, 10, 99999, 100000, -123456789012])
    assert g._render(ints.size, [g._Int(ints), b" "]).decode().split() == [str(i) for i in ints]


# ------------------------------------------------------------------------------------------------ mesh
MESH_CASES = [
    dict(),
    dict(joints=40, meshes=3, verts=517, weights_per_vert=4, seed=3),
    dict(joints=1, verts=3, weights_per_vert=3, seed=1),
    dict(joints=2, meshes=2, verts=65, vary_weights=False, weights_per_vert=2, seed=2),
    dict(joints=9, verts=200, crlf=True, comments=False, seed=4),
]


@pytest.mark.parametrize("kw", MESH_CASES, ids=lambda kw: ",".join(f"{k}={v}" for k, v in kw.items()) or "default")
def test_mesh_is_clean_and_reads_back_exactly(kw):
    m = make_mesh(**kw)
    assert _diags(_check([("/gen/m/gen.md5mesh", m.data)])) == []
    doc = read(m.data, "md5mesh")
    assert doc.issues == [] and doc.complete
    assert doc.num_joints.int_value == len(m.names) and doc.num_meshes.int_value == len(m.meshes)
    j = doc.joints
    assert j.names == m.names
    assert np.array_equal(j.ints("parent"), m.parents)
    assert np.array_equal(j.cols("x", "y", "z"), m.joint_pos)
    assert np.array_equal(j.cols("qx", "qy", "qz"), m.joint_quat)
    assert len(doc.meshes) == len(m.meshes)
    for got, sm in zip(doc.meshes, m.meshes):
        assert got.shader.value == sm.shader
        nv, nt, nw = sm.start.size, sm.tris.shape[0], sm.weight_joint.size
        assert (got.num_verts.int_value, got.num_tris.int_value, got.num_weights.int_value) == (nv, nt, nw)
        v = got.verts.values
        assert np.array_equal(v[:, 0], np.arange(nv)) and np.array_equal(v[:, 1:3], sm.uv)
        assert np.array_equal(v[:, 3], sm.start) and np.array_equal(v[:, 4], sm.count)
        t = got.tris.values
        assert np.array_equal(t[:, 0], np.arange(nt)) and np.array_equal(t[:, 1:4], sm.tris)
        w = got.weights.values
        assert np.array_equal(w[:, 0], np.arange(nw)) and np.array_equal(w[:, 1], sm.weight_joint)
        assert np.array_equal(w[:, 2], sm.bias) and np.array_equal(w[:, 3:6], sm.offset)
    if kw.get("crlf"):
        assert m.data.count(b"\r\n") == m.data.count(b"\n")
    assert (b"// meshes:" in m.data) == kw.get("comments", True)


def test_mesh_invariants():
    m = make_mesh(joints=30, meshes=2, verts=700, weights_per_vert=4, seed=11)
    # skeleton: one root first, parents before children, unique names, unit quaternions (printed)
    assert m.parents[0] == -1 and (m.parents[1:] >= 0).all() and (m.parents[1:] < np.arange(1, 30)).all()
    assert len(set(m.names)) == len(m.names) and all(m.names)
    assert ((m.joint_quat ** 2).sum(axis=1) < 1).all()
    jr = g._qmat(m.joint_quat)
    for sm in m.meshes:
        nv = sm.start.size
        assert sm.start[0] == 0 and np.array_equal(sm.start[1:], np.cumsum(sm.count)[:-1])
        assert sm.start[-1] + sm.count[-1] == sm.weight_joint.size and (sm.count >= 1).all()
        units = np.rint(sm.bias * SCALE).astype(np.int64)          # the printed decimals
        assert (units > 0).all()
        assert (np.add.reduceat(units, sm.start) == SCALE).all()   # sum to exactly 1 as decimals
        for i in range(0, nv, 37):
            js = sm.weight_joint[sm.start[i]:sm.start[i] + sm.count[i]]
            assert len(set(js.tolist())) == js.size
        t = sm.tris
        assert ((t >= 0) & (t < nv)).all()
        assert ((t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 0] != t[:, 2])).all()
        assert np.array_equal(np.unique(t), np.arange(nv))
        # bind = Σ bias·(R_j offset + t_j), brute force per vertex
        for i in range(0, nv, 53):
            p = np.zeros(3)
            for k in range(sm.start[i], sm.start[i] + sm.count[i]):
                jj = sm.weight_joint[k]
                p += sm.bias[k] * (jr[jj] @ sm.offset[k] + m.joint_pos[jj])
            assert np.allclose(p, sm.bind[i], atol=1e-9)


def test_mesh_argument_errors():
    with pytest.raises(ValueError):
        make_mesh(verts=2)
    with pytest.raises(ValueError):
        make_mesh(joints=0)


# ------------------------------------------------------------------------------------------------ anim
ANIM_CASES = [
    dict(),
    dict(flags="all"),
    dict(frames=1),
    dict(frames=2, flags="all"),
    dict(frames=61, frame_rate=30, bounds="conservative"),
    dict(frames=25, pad=0.5, crlf=True, comments=False),
]


@pytest.fixture(scope="module")
def mesh40():
    return make_mesh(joints=40, meshes=2, verts=300, seed=5)


@pytest.mark.parametrize("kw", ANIM_CASES, ids=lambda kw: ",".join(f"{k}={v}" for k, v in kw.items()) or "default")
def test_pair_is_clean_and_anim_reads_back_exactly(mesh40, kw):
    a = make_anim(mesh40, seed=9, **kw)
    # a one-frame anim animates nothing: a still pose, which only the portability note MD507 mentions
    assert _diags(_pair(mesh40, a)) == [] if a.num_components else _codes(_pair(mesh40, a)) == {"MD507"}
    doc = read(a.data, "md5anim")
    assert doc.issues == [] and doc.complete
    nf = kw.get("frames", 10)
    assert doc.num_frames.int_value == nf and doc.num_joints.int_value == len(mesh40.names)
    assert doc.frame_rate.int_value == kw.get("frame_rate", 24)
    assert doc.num_animated_components.int_value == a.num_components
    h = doc.hierarchy
    assert h.names == mesh40.names and np.array_equal(h.ints("parent"), mesh40.parents)
    assert np.array_equal(h.ints("flags"), a.flags) and np.array_equal(h.ints("start"), a.start)
    assert np.array_equal(doc.baseframe.values, a.baseframe)
    assert np.array_equal(doc.bounds.values, a.bounds)
    assert np.array_equal(doc.frames.numbers, np.arange(nf))
    mat = doc.frames.matrix(a.num_components)
    assert mat is not None and np.array_equal(mat, a.frames)


def test_anim_without_mesh_has_the_mesh_skeleton_and_is_clean():
    a = make_anim(joints=17, frames=12, seed=4)
    m = make_mesh(joints=17, seed=4)
    assert a.names == m.names and np.array_equal(a.parents, m.parents)
    assert _diags(_check([("/gen/solo/solo.md5anim", a.data)])) == []
    # "joints" bounds contain every joint of every frame (engine frame) with the margin
    _, t = g._model_space(g._engine_frame(a.pose, a.baseframe, True), a.parents)
    assert (a.bounds[:, None, :3] <= np.transpose(t, (2, 0, 1)) - 7.9).all()
    with pytest.raises(ValueError):
        make_anim(joints=5, bounds="exact")


@pytest.mark.parametrize("flags", ["mixed", "all"])
def test_anim_flags_spans_and_baseframe(mesh40, flags):
    a = make_anim(mesh40, frames=30, seed=2, flags=flags)
    pop = np.array([bin(int(f)).count("1") for f in a.flags])
    assert a.num_components == pop.sum()
    if flags == "all":
        assert (a.flags == 63).all() and np.array_equal(a.start, 6 * np.arange(len(a.names)))
    else:
        assert (a.start[pop == 0] == 0).all() and (pop == 0).any() and (pop == 6).any()
        assert ((a.flags != 0) & (a.flags != 63)).any()       # partial flag sets occur
        anim_j = np.flatnonzero(pop)
        assert np.array_equal(a.start[anim_j], np.concatenate([[0], np.cumsum(pop[anim_j])[:-1]]))
        # a component gets a bit only if it moves; every unflagged component stays at the baseframe
        bits = (a.flags[:, None] >> np.arange(6)) & 1
        moves = (a.pose != a.baseframe[None]).any(axis=0)
        assert np.array_equal(bits.astype(bool), moves)
    # the pose the engine rebuilds (bit order, baseframe fills) and baseframe == frame 0 as printed
    assert np.array_equal(engine_pose(a.flags, a.start, a.baseframe, a.frames), a.pose)
    assert np.array_equal(a.pose[0], a.baseframe)
    # quaternions after mixing stay unit (printed x²+y²+z² < 1), and w never crosses 0 between frames
    n2 = (a.pose[..., 3:] ** 2).sum(axis=-1)
    assert (n2 < 1).all() and (1 - n2 > 0.01).all()
    # the bounds: one line per frame, min <= max
    assert a.bounds.shape == (30, 6) and (a.bounds[:, :3] <= a.bounds[:, 3:]).all()


def test_baseframe_rest_only_warns_baseframe_not_frame_zero(mesh40):
    a = make_anim(mesh40, frames=12, seed=3, baseframe="rest")
    assert _codes(_pair(mesh40, a)) == {"MD506"}
    # the rest baseframe poses the mesh in its bind pose
    lo, hi = skin_frames(mesh40, a.baseframe[None])
    bind = np.concatenate([sm.bind for sm in mesh40.meshes])
    assert np.allclose(lo[0], bind.min(axis=0), atol=1e-6) and np.allclose(hi[0], bind.max(axis=0), atol=1e-6)


# -------------------------------------------------------------------------------------------- skinning
def _brute_force_extent(mesh, pose):
    """Reference: quaternion maths per joint and vertex, no vectorisation tricks."""
    nf, nj = pose.shape[0], len(mesh.names)
    out = np.zeros((nf, 6))
    for f in range(nf):
        rot, pos = [None] * nj, [None] * nj
        for j in range(nj):
            x, y, z = pose[f, j, 3:6]
            w = -np.sqrt(abs(1 - x * x - y * y - z * z))
            rl = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                           [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                           [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
            p = mesh.parents[j]
            if p < 0:
                rot[j], pos[j] = rl, pose[f, j, 0:3].copy()
            else:
                rot[j], pos[j] = rot[p] @ rl, pos[p] + rot[p] @ pose[f, j, 0:3]
        verts = []
        for sm in mesh.meshes:
            for i in range(sm.start.size):
                v = np.zeros(3)
                for k in range(sm.start[i], sm.start[i] + sm.count[i]):
                    jj = sm.weight_joint[k]
                    v += sm.bias[k] * (rot[jj] @ sm.offset[k] + pos[jj])
                verts.append(v)
        verts = np.array(verts)
        out[f] = np.concatenate([verts.min(axis=0), verts.max(axis=0)])
    return out


def test_skinning_oracle_matches_brute_force_and_bounds_are_tight():
    m = make_mesh(joints=8, meshes=2, verts=40, weights_per_vert=3, seed=21)
    a = make_anim(m, frames=4, seed=21, root_offset=(3.5, -2.0, 7.25))
    ref = _brute_force_extent(m, g._engine_frame(a.pose, a.baseframe, True))
    lo, hi = skin_frames(m, a.pose, engine_baseframe=a.baseframe)
    assert np.allclose(np.concatenate([lo, hi], axis=1), ref, atol=1e-9, rtol=0)
    # "exact" bounds contain the engine-frame mesh and are tight (rounded outwards by <= 2e-10)
    assert (a.bounds[:, :3] <= ref[:, :3]).all() and (a.bounds[:, 3:] >= ref[:, 3:]).all()
    assert np.abs(a.bounds - ref).max() < 3e-10
    # "naive": the same mesh without removing the root's base translation -> off by root_offset
    naive = make_anim(m, frames=4, seed=21, root_offset=(3.5, -2.0, 7.25), bounds="naive")
    shift = np.tile([3.5, -2.0, 7.25], 2)
    assert np.abs(naive.bounds - a.bounds - shift).max() < 1e-8
    # "conservative" contains "exact"
    cons = make_anim(m, frames=4, seed=21, root_offset=(3.5, -2.0, 7.25), bounds="conservative")
    assert (cons.bounds[:, :3] <= a.bounds[:, :3]).all() and (cons.bounds[:, 3:] >= a.bounds[:, 3:]).all()


def test_shrunk_bounds_are_caught_by_the_pair_rule(mesh40):
    """Sanity: the pair check really runs on generated pairs (so 'no diagnostics' means something)."""
    a = make_anim(mesh40, frames=10, seed=1, pad=-3.0)
    assert "MD604" in _codes(_pair(mesh40, a))


ROOT_OFFSET = (0.0, 0.0, 40.0)


def test_root_offset_naive_bounds_are_flagged(mesh40):
    """Bounds around the pose as the file's numbers place it are off by the root's base translation
    in the engine (docs/engine.md §5.5): MD604 reports exactly that offset, on every frame."""
    import re
    a = make_anim(mesh40, frames=10, seed=6, root_offset=ROOT_OFFSET, bounds="naive")
    (d,) = [d for r in _pair(mesh40, a) for d in r.diagnostics]
    assert d.code == "MD604" and "-z" in d.message and "10 of 10 frames" in d.message
    amount = float(re.search(r"extends ([0-9.]+) units", d.message).group(1))
    assert abs(amount - ROOT_OFFSET[2]) < 0.01


def test_root_offset_engine_frame_bounds_are_clean(mesh40):
    a = make_anim(mesh40, frames=10, seed=6, root_offset=ROOT_OFFSET, bounds="exact")
    assert _diags(_pair(mesh40, a)) == []


def test_root_offset_is_in_the_baseframe_and_frames(mesh40):
    a = make_anim(mesh40, frames=10, seed=6, root_offset=ROOT_OFFSET)
    assert np.array_equal(a.baseframe[0, :3], ROOT_OFFSET)
    assert (a.pose[:, 0, 2] > 35).all()          # the root's frames move around the offset


# ---------------------------------------------------------------------------------------------- camera
@pytest.mark.parametrize("frames,cuts", [(1, None), (2, None), (20, None), (200, None), (30, [1, 14, 28]),
                                         (12, [])])
def test_camera_is_clean_and_reads_back(frames, cuts):
    data = make_camera(frames=frames, cuts=cuts, seed=frames)
    assert _diags(_check([("/gen/cam/c.md5camera", data)])) == []
    doc = read(data, "md5camera")
    assert doc.issues == [] and doc.complete
    assert doc.num_frames.int_value == frames and len(doc.camera) == frames
    got = [c.int_value for c in doc.cuts]
    assert doc.num_cuts.int_value == len(got)
    if cuts is not None:
        assert got == cuts
    assert all(1 <= c <= frames - 2 for c in got) and got == sorted(set(got))
    cam = doc.camera.values
    assert ((cam[:, 6] > 10) & (cam[:, 6] < 120)).all()
    assert ((cam[:, 3:6] ** 2).sum(axis=1) < 1).all()
    assert make_camera(frames=frames, cuts=cuts, seed=frames) == data


def test_camera_rejects_bad_cuts():
    for cuts in ([0], [5, 5], [7, 3], [9]):
        with pytest.raises(ValueError):
            make_camera(frames=10, cuts=cuts)


# ------------------------------------------------------------------------------------------------- def
@pytest.mark.parametrize("quote", [True, False])
def test_def_folder_pairs_by_the_def_and_is_clean(tmp_path, quote):
    mdir = tmp_path / "models" / "md5" / "gen"
    mdir.mkdir(parents=True)
    (tmp_path / "def").mkdir()
    mesh = make_mesh(joints=14, verts=150, seed=8)
    other = make_mesh(joints=6, verts=64, seed=9)                 # a decoy: folder pairing cannot decide
    walk = make_anim(mesh, frames=9, seed=8)
    idle = make_anim(mesh, frames=5, seed=10, flags="all")
    files = {mdir / "hero.md5mesh": mesh.data, mdir / "decoy.md5mesh": other.data,
             mdir / "walkcycle.md5anim": walk.data, mdir / "stand.md5anim": idle.data}
    decl = make_def([("hero", "models/md5/gen/hero.md5mesh",
                      [("walk", "models/md5/gen/walkcycle.md5anim"), ("idle", "models/md5/gen/stand.md5anim")])],
                    quote=quote)
    assert (b'"models/md5/gen/hero.md5mesh"' in decl) == quote
    files[tmp_path / "def" / "hero.def"] = decl
    for p, d in files.items():
        p.write_bytes(d)
    reports = _check([(str(p), d) for p, d in files.items()], disk=True)
    assert _diags(reports) == []
    anims = [r for r in reports if r.path.endswith(".md5anim")]
    assert [(r.pairing, os.path.basename(r.paired_mesh or "")) for r in anims] == [("def", "hero.md5mesh")] * 2


def test_def_validation():
    ok = make_def([("m", "models/a.md5mesh", [("idle", "models/a_idle.md5anim")])])
    assert ok.count(b"model m {") == 1 and b"anim\tidle" in ok
    for bad in ([("m", "models/a.md5mesh", [("x1", "models/a.md5anim")])],       # alias rejected by the engine
                [("m", "models/a.md5mesh", [("idle", "a.md5anim"), ("idle", "b.md5anim")])],
                [("m", "models/a.MD5MESH", [])],
                [("m", "models/a.md5mesh", [("idle", "models/a.anim")])]):
        with pytest.raises(ValueError):
            make_def(bad)


# ------------------------------------------------------------------------------ determinism, sizes, CLI
def test_deterministic():
    assert make_mesh(joints=20, verts=400, seed=3).data == make_mesh(joints=20, verts=400, seed=3).data
    assert make_mesh(joints=20, verts=400, seed=3).data != make_mesh(joints=20, verts=400, seed=4).data
    m = make_mesh(joints=20, verts=400, seed=3)
    assert make_anim(m, frames=15, seed=1).data == make_anim(m, frames=15, seed=1).data
    assert make_anim(m, frames=15, seed=1).data != make_anim(m, frames=15, seed=2).data
    assert make_camera(frames=40, seed=2) == make_camera(frames=40, seed=2)


def test_parse_mesh_reads_a_generated_mesh_back(mesh40):
    p = parse_mesh(mesh40.data)
    assert p.names == mesh40.names and np.array_equal(p.parents, mesh40.parents)
    assert np.array_equal(p.joint_pos, mesh40.joint_pos) and np.array_equal(p.joint_quat, mesh40.joint_quat)
    for a, b in zip(p.meshes, mesh40.meshes):
        for f in ("uv", "start", "count", "tris", "weight_joint", "bias", "offset", "bind"):
            assert np.array_equal(getattr(a, f), getattr(b, f)), f
    assert make_anim(p, frames=7, seed=1).data == make_anim(mesh40, frames=7, seed=1).data


def test_five_megabyte_files_are_quick_and_clean():
    t0 = time.perf_counter()
    m = mesh_of_size(5.0, seed=1)
    t1 = time.perf_counter()
    a = anim_of_size(5.0, m, seed=1)
    t2 = time.perf_counter()
    print(f"\n5 MB mesh: {len(m.data) / 1e6:.2f} MB in {t1 - t0:.2f} s; "
          f"5 MB anim (conservative bounds): {len(a.data) / 1e6:.2f} MB, {a.num_frames} frames in {t2 - t1:.2f} s")
    assert abs(len(m.data) / 5e6 - 1) < 0.1 and abs(len(a.data) / 5e6 - 1) < 0.1
    assert _diags(_pair(m, a, name="big")) == []


def test_write_pair_and_cli(tmp_path):
    mp, ap = write_pair(tmp_path / "p", "hero", seed=2, joints=10, verts=100, frames=6, flags="all")
    assert os.path.basename(mp) == "hero.md5mesh" and os.path.basename(ap) == "hero_idle.md5anim"
    with pytest.raises(TypeError):
        write_pair(tmp_path / "q", "x", nonsense=1)
    out = tmp_path / "cli"
    assert g.main(["mesh", "--joints", "9", "--verts", "120", "--seed", "3", "-o", str(out / "a.md5mesh")]) == 0
    assert g.main(["anim", "--mesh", str(out / "a.md5mesh"), "--frames", "8", "--seed", "3",
                   "-o", str(out / "a_idle.md5anim")]) == 0
    assert g.main(["pair", "--joints", "7", "--verts", "90", "--frames", "5", "--def", "--name", "duo",
                   "-o", str(out / "duo")]) == 0
    assert g.main(["camera", "--frames", "30", "--cuts", "10,20", "-o", str(out / "c.md5camera")]) == 0
    assert g.main(["def", "--model", "a", "--mesh", "models/a.md5mesh", "--anim", "idle=models/a_idle.md5anim",
                   "-o", str(out / "a.def")]) == 0
    assert g.main(["camera", "--frames", "5", "--cuts", "4", "-o", str(out / "bad.md5camera")]) == 2
    # the CLI's mesh is make_mesh's, and anim --mesh reads it back
    assert (out / "a.md5mesh").read_bytes() == make_mesh(joints=9, verts=120, seed=3).data
    assert (out / "a_idle.md5anim").read_bytes() == make_anim(make_mesh(joints=9, verts=120, seed=3),
                                                              frames=8, seed=3).data
    files = [p for p in sorted(out.rglob("*")) if p.is_file() and p.name != "bad.md5camera" and p.suffix != ".def"]
    files += [Path(mp), Path(ap)]
    reports = _check([(str(p), p.read_bytes()) for p in files], disk=True)
    assert _diags(reports) == []
    assert all(r.paired_mesh for r in reports if r.path.endswith(".md5anim"))


def test_module_runs_as_a_script(tmp_path):
    r = subprocess.run([sys.executable, "-m", "tests.generate", "mesh", "--size-mb", "0.2", "-o",
                        str(tmp_path / "s.md5mesh")], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "MB" in r.stderr and 0.15e6 < (tmp_path / "s.md5mesh").stat().st_size < 0.25e6
