"""--jobs: grouping for pairing, and output identical to --jobs 1 whatever N is."""
from __future__ import annotations

import json

from app.config import Config
from app.jobs import Item, make_groups
from tests.helpers import md5lint, write
from tests.seeds import ANIM_OK, MESH_BAD, MESH_INFO, MESH_OK

PLAN = Config().plan(disk=True)


def items(paths, kinds=None):
    out = []
    for i, p in enumerate(paths):
        k = p.rsplit(".", 1)[-1]
        out.append(Item(index=i, path=p, plan=PLAN, read_from=p, kind=k))
    return out


def test_folders_with_meshes_and_anims_stay_together():
    its = items(["a/m.md5mesh", "a/w.md5anim", "a/r.md5anim", "b/x.md5mesh", "b/y.md5mesh", "c/z.md5anim"])
    groups = make_groups(its)
    sets = [[it.path for it in g.items] for g in groups]
    assert ["a/m.md5mesh", "a/w.md5anim", "a/r.md5anim"] in sets
    assert ["b/x.md5mesh"] in sets and ["b/y.md5mesh"] in sets and ["c/z.md5anim"] in sets


def test_def_links_folders(tmp_path):
    d = write(tmp_path, "def/imp.def", 'model imp {\n mesh models/imp/imp.md5mesh\n anim idle models/anims/idle.md5anim\n}\n')
    its = [Item(index=0, path=str(d), plan=PLAN, read_from=str(d), kind="def"),
           Item(index=1, path=str(tmp_path / "models/imp/imp.md5mesh"), plan=PLAN, kind="md5mesh"),
           Item(index=2, path=str(tmp_path / "models/anims/idle.md5anim"), plan=PLAN, kind="md5anim"),
           Item(index=3, path=str(tmp_path / "models/other/o.md5mesh"), plan=PLAN, kind="md5mesh")]
    groups = make_groups(its)
    assert [it.index for it in groups[0].items] == [0, 1, 2]
    assert [it.index for it in groups[1].items] == [3]


def test_explicit_mesh_is_one_group():
    its = items(["m.md5mesh", "x/a.md5anim", "y/b.md5anim"])
    groups = make_groups(its, mesh="m.md5mesh")
    assert len(groups) == 1 and groups[0].mesh == "m.md5mesh"


def test_parallel_output_identical_to_serial(tmp_path):
    variants = [MESH_OK, MESH_BAD, MESH_INFO]
    for i in range(48):      # enough files to start a pool (app.jobs.PARALLEL_MIN_FILES)
        folder = f"set{i % 7}"
        write(tmp_path, f"{folder}/m{i:02d}.md5mesh", variants[i % 3])
        if i % 4 == 0:
            write(tmp_path, f"{folder}/a{i:02d}.md5anim", ANIM_OK)
    outs = {}
    for jobs in ("1", "2", "3"):
        r = md5lint("check", "--jobs", jobs, "--format", "json", ".", cwd=tmp_path)
        assert r.returncode == 1, r.stderr
        outs[jobs] = r.stdout
    assert outs["1"] == outs["2"] == outs["3"]
    files = json.loads(outs["1"])["files"]
    assert [f["path"] for f in files] == sorted(f["path"] for f in files)
    assert len(files) == 48 + 12
    text1 = md5lint("check", "--jobs", "1", ".", cwd=tmp_path).stdout
    text2 = md5lint("check", "--jobs", "2", ".", cwd=tmp_path).stdout
    assert text1 == text2


def test_pool_is_used_and_matches_in_process(tmp_path, monkeypatch):
    from app import jobs
    for i in range(20):
        write(tmp_path, f"d{i}/m.md5mesh", MESH_BAD if i % 2 else MESH_OK)
    its = [Item(index=i, path=str(tmp_path / f"d{i}/m.md5mesh"), plan=PLAN,
                read_from=str(tmp_path / f"d{i}/m.md5mesh"), kind="md5mesh", size=100) for i in range(20)]
    groups = make_groups(its)
    serial = jobs.run(groups, 1)
    called = []
    real = jobs._run_pool
    monkeypatch.setattr(jobs, "_run_pool", lambda *a: called.append(1) or real(*a))
    parallel = jobs.run(groups, 2)
    assert called
    assert [r.model_dump() for r in serial] == [r.model_dump() for r in parallel]
