"""Python-level cases for the structure and skeleton rules that fixtures cannot express:
per-case severities, options, folding of frame findings, and declared counts that must not allocate."""
from __future__ import annotations

from pathlib import Path

from rules.config import LintConfig
from rules.engine import lint
from schemas.reader import read
from tests.paths import FIXTURES

FIX = FIXTURES / "rules"


def _lint(path: Path, *select, options=None):
    data = path.read_bytes()
    return lint(read(data, path.suffix[1:]), LintConfig(select=select, options=options or {}))


def _severities(rule, case):
    path = next((FIX / rule).glob(case + ".*"))
    return [d.severity for d in _lint(path, rule)]


def test_extra_meshes_and_frames_are_warnings_missing_ones_errors():
    assert _severities("mesh-count-mismatch", "fails_more_meshes_warning") == ["warning"]
    assert _severities("mesh-count-mismatch", "fails_fewer_meshes") == ["error"]
    assert _severities("frame-count-mismatch", "fails_more_frames_warning") == ["warning"]
    assert _severities("frame-count-mismatch", "fails_fewer_frames") == ["error"]


def test_multiple_roots_is_an_error_only_in_anims():
    assert _severities("multiple-root-joints", "fails_mesh_second_root") == ["warning"]
    assert _severities("multiple-root-joints", "fails_anim_two_extra_roots") == ["error", "error"]


def test_frame_quaternions_fold_per_joint_with_worst_frame_and_count():
    path = FIX / "invalid-quaternion" / "fails_frames_mixed_with_baseframe.md5anim"
    (d,) = _lint(path, "invalid-quaternion")
    assert d.path == "frames[2].values[1]"
    assert "frame 2" in d.message and "2 frames exceed" in d.message


def test_quaternion_tolerance_option():
    path = FIX / "invalid-quaternion" / "fails_baseframe.md5anim"    # x²+y²+z² = 1.002001
    assert _lint(path, "invalid-quaternion")
    assert not _lint(path, "invalid-quaternion", options={"invalid-quaternion": {"tolerance": 0.01}})


def test_element_index_mismatch_reports_once_per_block():
    (d,) = _lint(FIX / "element-index-mismatch" / "fails_one_based_verts.md5mesh", "element-index-mismatch")
    assert d.path == "meshes[0].verts[0].index" and "3 of 3 verts" in d.message


def test_huge_declared_counts_cost_nothing():
    text = (FIX / "vert-count-mismatch" / "passes_equal.md5mesh").read_text()
    text = text.replace("numverts 3", "numverts 2000000000").replace("numMeshes 1", "numMeshes 1999999999")
    diags = lint(read(text.encode(), "md5mesh"), LintConfig(select=("MD1", "MD2", "MD3"),
                                                            ignore=("content-before-version",)))
    assert {d.rule for d in diags} == {"vert-count-mismatch", "mesh-count-mismatch"}
