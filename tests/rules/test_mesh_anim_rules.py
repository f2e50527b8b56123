"""Python-level cases of the md5mesh (MD4xx) and md5anim (MD5xx) rules: options, and that the
vectorised checks stay quiet on large clean inputs."""
from __future__ import annotations

import numpy as np

from rules.config import LintConfig
from rules.engine import lint, resolve
from schemas.reader import read
from tests.paths import FIXTURES
from tests.seeds import MESH_HEAD

# verts 0 and 1 have 2 weights each, summing to 0.75 and 1.0035
MESH = (FIXTURES / "rules/weight-sum-not-one/fails_sums_off.md5mesh").read_bytes()


def _rules(data: bytes, kind: str, **options) -> list[str]:
    cfg = LintConfig(select=("MD4", "MD5"), options=options)
    return [d.rule for d in lint(read(data, kind), resolve(cfg))]


def test_weight_sum_tolerance_option():
    assert _rules(MESH, "md5mesh") == ["weight-sum-not-one"] * 2
    assert _rules(MESH, "md5mesh", **{"weight-sum-not-one": {"tolerance": 0.01}}) == ["weight-sum-not-one"]
    assert _rules(MESH, "md5mesh", **{"weight-sum-not-one": {"tolerance": 0.3}}) == []


def test_too_many_weights_option():
    data = MESH
    assert "too-many-weights" in _rules(data, "md5mesh", **{"too-many-weights": {"max_weights": 1}})
    assert "too-many-weights" not in _rules(data, "md5mesh")


def _big_mesh(n: int) -> bytes:
    """n verts, one weight each, n - 2 triangles (a fan): every rule must stay quiet."""
    i = np.arange(n)
    verts = "".join(f"\tvert {k} ( 0 0 ) {k} 1\n" for k in i)
    tris = "".join(f"\ttri {k} 0 {k + 1} {k + 2}\n" for k in range(n - 2))
    weights = "".join(f"\tweight {k} 0 1 ( {k} 0 0 )\n" for k in i)
    return MESH_HEAD + (f'mesh {{\n\tshader "m"\n\tnumverts {n}\n{verts}\tnumtris {n - 2}\n{tris}'
                        f"\tnumweights {n}\n{weights}}}\n").encode()


def test_clean_large_mesh_has_no_findings():
    assert _rules(_big_mesh(20000), "md5mesh") == []
