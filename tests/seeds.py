"""The small hand-written MD5 files the tests share, typed once (issue #8).

Larger or randomised files come from tests/generate.py; the rule fixtures are files under
tests/fixtures/rules/. What is here is small enough to read at a glance and to edit with
``str.replace`` in a test (say so there when a test's copy differs on purpose).

* ``MESH_OK``: one joint, one mesh of one triangle, three weights of bias 1 on the root: md5lint
  reports nothing. ``MESH_BAD``: weight 1 points at joint 5 (weight-joint-out-of-range, an error,
  on line ``BAD_LINE``). ``MESH_INFO``: the triangle is degenerate (degenerate-triangle, info only).
* ``ANIM_OK``: an anim of that skeleton (2 frames, the root's translation animated): clean, and it
  pairs with ``MESH_OK``.
* ``VALID_MESH`` / ``BROKEN_MESH``: ``MESH_OK`` as bytes, and with weight 2 pointing at joint 7
  (weight-joint-out-of-range): the service and browser tests post bytes.
* ``MESH_HEAD``: the start of ``MESH_OK`` up to its ``mesh {`` block (version, counts, joints), bytes,
  for tests that append mesh blocks of their own (``numMeshes 1``).
* ``V6_MESH`` / ``V6_ANIM``: the MD5Version 6 layout (bones; channels), one of each.
"""
from __future__ import annotations

MESH_OK = """MD5Version 10
commandline ""

numJoints 1
numMeshes 1

joints {
\t"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}

mesh {
\tshader "models/box"
\tnumverts 3
\tvert 0 ( 0 0 ) 0 1
\tvert 1 ( 1 0 ) 1 1
\tvert 2 ( 0 1 ) 2 1
\tnumtris 1
\ttri 0 0 1 2
\tnumweights 3
\tweight 0 0 1 ( 0 0 0 )
\tweight 1 0 1 ( 1 0 0 )
\tweight 2 0 1 ( 0 1 0 )
}
"""
# weight 1 points at joint 5 of a 1-joint skeleton: weight-joint-out-of-range (error)
MESH_BAD = MESH_OK.replace("weight 1 0 1 ( 1 0 0 )", "weight 1 5 1 ( 1 0 0 )")
BAD_LINE = MESH_OK.splitlines().index("\tweight 1 0 1 ( 1 0 0 )") + 1
# a degenerate triangle only (info)
MESH_INFO = MESH_OK.replace("tri 0 0 1 2", "tri 0 0 0 2")

ANIM_OK = """MD5Version 10
commandline ""

numFrames 2
numJoints 1
frameRate 24
numAnimatedComponents 3

hierarchy {
\t"origin" -1 7 0
}

bounds {
\t( -1 -1 -1 ) ( 1 1 1 )
\t( -1 -1 -1 ) ( 1 1 1 )
}

baseframe {
\t( 0 0 0 ) ( 0 0 0 )
}

frame 0 {
\t0 0 0
}

frame 1 {
\t0 0 1
}
"""

VALID_MESH = MESH_OK.encode()
# the same mesh with a weight pointing at a joint that does not exist
BROKEN_MESH = VALID_MESH.replace(b"weight 2 0 1", b"weight 2 7 1")

MESH_HEAD = VALID_MESH[: VALID_MESH.index(b"mesh {")]

# MD5Version 6 (the pre-release layout): one diagnostic by default, its structure on request.
# The mesh's header line says 10 on purpose: the version is told by the layout (numbones ...).
V6_MESH = b'''MD5Version 10
commandline ""

numbones 2

bone 0 {
\tname "origin"
\tbindpos 0 0 0
\tbindmat 1 0 0 0 1 0 0 0 1
}

bone 1 {
\tname "arm"
\tbindpos 0 0 10
\tbindmat 1 0 0 0 1 0 0 0 1
\tparent "origin"
}

nummeshes 1

mesh 0 {
\tshader "data\\\\box.tga"

\tnumverts 3
\tvert 0 0 0 0 1
\tvert 1 1 0 1 1
\tvert 2 0 1 2 1

\tnumtris 1
\ttri 0 0 1 2

\tnumweights 3
\tweight 0 0 1.000000 0 0 0
\tweight 1 1 1.000000 1 0 0
\tweight 2 1 1.000000 0 1 0
}
'''

V6_ANIM = b'''MD5Version 6
commandline ""

numchannels 1

channel 0 {
\tjoint "arm"
\tattribute "yaw"
\tstarttime 0.000000
\tendtime 0.125000
\tframerate 24.000000

\tstrings 0

\trange 0 3
\tkeys 3
\t\t0.0 0.5 1.0
}
'''
