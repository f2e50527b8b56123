"""A value exactly at a documented tolerance, as written in decimal, passes (issue #10 item 3).

The per-rule boundary cases are fixtures (tests/fixtures/rules/*/passes_exactly_at_tolerance.*,
fails_just_beyond_tolerance.*); the bounds test needs a mesh and an anim together, so it is here.
"""
from __future__ import annotations

import numpy as np
import pytest

from rules._shared.tolerance import beyond
from tests.helpers import InputFile, check_files
from tests.seeds import VALID_MESH

# the shared one-triangle mesh, its vertex 0 lifted to z = 2.5 (the skinned point the bounds must hold)
MESH = VALID_MESH.replace(b"weight 0 0 1 ( 0 0 0 )", b"weight 0 0 1 ( 0 0 2.5 )")
assert MESH != VALID_MESH

# one still frame of the mesh's skeleton (not ANIM_OK: no animated components), its bounds' max z given
ANIM = """MD5Version 10
commandline ""
numFrames 1
numJoints 1
frameRate 24
numAnimatedComponents 0
hierarchy {
\t"origin" -1 0 0
}
bounds {
\t( 0 0 0 ) ( 1 1 MAXZ )
}
baseframe {
\t( 0 0 0 ) ( 0 0 0 )
}
frame 0 {
}
"""


@pytest.mark.parametrize("maxz,fires", [("1.5", False), ("1.4999", True), ("1.6", False)])
def test_bounds_excess_exactly_at_the_tolerance_passes(maxz, fires):
    """The skinned vertex reaches z = 2.5: bounds maxz 1.5 exceed by exactly the 1-unit tolerance."""
    reports = check_files([InputFile("p/m.md5mesh", MESH), InputFile("p/m_a.md5anim", ANIM.replace("MAXZ", maxz).encode())],
                          disk=False)
    codes = [d.code for d in reports[1].diagnostics]
    assert reports[1].paired_mesh == "p/m.md5mesh"
    assert ("MD604" in codes) is fires, codes


def test_beyond_tolerates_only_rounding():
    assert not beyond(abs((0.333 + 0.333 + 0.333) - 1.0), 0.001)       # 0.999 as written
    assert not beyond(abs((0.5 + 0.501) - 1.0), 0.001)                # 1.001 as written
    assert beyond(abs((0.4995 + 0.4994) - 1.0), 0.001)                # 0.9989
    assert beyond(1.0 + 1e-10 + 0.001, 1.001)                         # a 1e-10 excess still counts
    assert not beyond(np.nan, 1.0)
