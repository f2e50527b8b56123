"""Python-level cases of the md5mesh (MD4xx) and md5anim (MD5xx) rules: options, and that the
vectorised checks stay quiet on large clean inputs."""
from __future__ import annotations

import numpy as np

from rules.config import LintConfig
from rules.engine import lint, resolve
from schemas.reader import read

MESH = b"""MD5Version 10
commandline ""
numJoints 1
numMeshes 1
joints {
\t"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}
mesh {
\tshader "models/box"
\tnumverts 3
\tvert 0 ( 0 0 ) 0 2
\tvert 1 ( 1 0 ) 2 1
\tvert 2 ( 0 1 ) 3 1
\tnumtris 1
\ttri 0 0 1 2
\tnumweights 4
\tweight 0 0 0.5 ( 0 0 0 )
\tweight 1 0 0.495 ( 0 0 0 )
\tweight 2 0 1 ( 1 0 0 )
\tweight 3 0 1 ( 0 1 0 )
}
"""


def _rules(data: bytes, kind: str, **options) -> list[str]:
    cfg = LintConfig(select=("MD4", "MD5"), options=options)
    return [d.rule for d in lint(read(data, kind), resolve(cfg))]


def test_weight_sum_tolerance_option():
    assert _rules(MESH, "md5mesh") == ["weight-sum-not-one"]          # 0.995 is off by 0.005
    assert _rules(MESH, "md5mesh", **{"weight-sum-not-one": {"tolerance": 0.01}}) == []


def test_too_many_weights_option():
    data = MESH   # vert 0 has 2 weights
    assert "too-many-weights" in _rules(data, "md5mesh", **{"too-many-weights": {"max_weights": 1}})
    assert "too-many-weights" not in _rules(data, "md5mesh")


def _big_mesh(n: int) -> bytes:
    """n verts, one weight each, n - 2 triangles (a fan): every rule must stay quiet."""
    i = np.arange(n)
    verts = "".join(f"\tvert {k} ( 0 0 ) {k} 1\n" for k in i)
    tris = "".join(f"\ttri {k} 0 {k + 1} {k + 2}\n" for k in range(n - 2))
    weights = "".join(f"\tweight {k} 0 1 ( {k} 0 0 )\n" for k in i)
    return (f'MD5Version 10\ncommandline ""\nnumJoints 1\nnumMeshes 1\njoints {{\n\t"origin" -1 ( 0 0 0 ) '
            f'( 0 0 0 )\n}}\nmesh {{\n\tshader "m"\n\tnumverts {n}\n{verts}\tnumtris {n - 2}\n{tris}'
            f"\tnumweights {n}\n{weights}}}\n").encode()


def test_clean_large_mesh_has_no_findings():
    assert _rules(_big_mesh(20000), "md5mesh") == []
