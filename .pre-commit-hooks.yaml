- id: md5lint
  name: md5lint (id Tech 4 MD5 models)
  description: Validate and lint .md5mesh, .md5anim and .md5camera files.
  entry: md5lint check --force-exclude
  language: python
  files: \.md5(mesh|anim|camera)$
  # one invocation sees a mesh and its anims together (pair rules); md5lint parallelises itself.
  # Staged files are paired with the meshes, anims and .def files on disk (docs/ci.md, pre-commit).
  require_serial: true
  minimum_pre_commit_version: "3.0.0"
