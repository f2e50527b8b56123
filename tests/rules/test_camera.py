"""md5camera reader (schemas/reader/camera.py) and the MD7xx rules on real and broken files."""
from __future__ import annotations

import pytest

from rules.config import LintConfig
from rules.engine import lint
from schemas.reader import read

GOOD = (b'MD5Version 10\ncommandline "camera"\nnumFrames 3\nframeRate 24\nnumCuts 1\ncuts {\n\t1\n}\n'
        b'camera {\n\t( 0 0 64 ) ( 0 0 0 ) 90\n\t( 8 0 64 ) ( 0 0 - 0.5 ) 90\n\t( -1.5 2 3 ) ( 0.1 0.2 0.3 ) 75.5\n}\n')


def rules_of(data: bytes, select=("MD7",)):
    return [d.rule for d in lint(read(data, "md5camera"), LintConfig(select=select))]


def test_reads_every_field():
    d = read(GOOD, "md5camera")
    assert d.kind == "md5camera" and d.complete and not d.issues
    assert (d.num_frames.value, d.frame_rate.value, d.num_cuts.value) == (3, 24, 1)
    assert [c.value for c in d.cuts] == [1]
    assert d.camera.values.shape == (3, 7)
    assert d.camera.values[1, 5] == -0.5          # '-' then a number token
    assert d.camera.values[2].tolist() == [-1.5, 2, 3, 0.1, 0.2, 0.3, 75.5]
    assert d.camera.row_path(2, "fov") == "camera[2].fov"
    assert rules_of(GOOD, ("ALL",)) == []


def test_broken_record_is_one_issue_and_keeps_the_row():
    data = GOOD.replace(b"( 8 0 64 )", b"( 8 x 64 )")
    d = read(data, "md5camera")
    assert [i.rule for i in d.issues] == ["unexpected-token"]
    assert len(d.camera) == 3                     # the broken record is kept (NaN), no count cascade
    assert "camera-frame-count-mismatch" not in rules_of(data)


def test_truncated_file_reports_eof_without_count_cascade():
    data = GOOD[: GOOD.index(b"\t( -1.5")]
    d = read(data, "md5camera")
    assert [i.rule for i in d.issues] == ["unexpected-eof"]
    assert rules_of(data) == []


def test_missing_header_line_is_reported_once():
    data = GOOD.replace(b"numCuts 1\n", b"")
    d = read(data, "md5camera")
    assert [i.rule for i in d.issues] == ["unexpected-token"]
    assert "numCuts" in d.issues[0].message


@pytest.mark.parametrize("version", [b"6", b"11", b"12"])
def test_other_versions_are_one_diagnostic(version):
    data = GOOD.replace(b"MD5Version 10", b"MD5Version " + version)
    diags = lint(read(data, "md5camera"))
    assert [d.rule for d in diags if d.severity != "info"] == ["unsupported-version"]


def test_empty_and_garbage_never_raise():
    for data in (b"", b"\x00\x01", b"MD5Version", b"MD5Version 10 commandline", b"cuts { camera {",
                 GOOD.replace(b"}", b"{"), GOOD * 2, GOOD[::-1]):
        read(data, "md5camera")
        lint(read(data, "md5camera"))


def test_nan_and_trailing_content():
    d = read(GOOD.replace(b"75.5", b"nan") + b"extra", "md5camera")
    assert sorted(i.rule for i in d.issues) == ["invalid-number", "trailing-content"]


def test_rules_on_the_corpus_camera(corpus_dir):
    data = (corpus_dir / "assimp" / "invalid-InvalidCameraCut.md5camera").read_bytes()
    assert rules_of(data) == ["camera-cut-out-of-range"]


def test_messages_quote_the_engine():
    bad = GOOD.replace(b"numCuts 1", b"numCuts 4")
    (d,) = [x for x in lint(read(bad, "md5camera"), LintConfig(select=("MD7",)))]
    assert d.rule == "invalid-camera-cut-count" and "Invalid number of camera cuts: 4" in d.message
    assert (d.line, d.column) == (5, 9)
