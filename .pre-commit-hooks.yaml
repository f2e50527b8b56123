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
- id: md5lint-fix
  name: md5lint --fix (id Tech 4 MD5 models)
  description: Fix what md5lint can fix safely in .md5mesh, .md5anim and .md5camera files, then check them.
  # like ruff's hook: the fixed files are written in place, so pre-commit fails the hook ("files were
  # modified by this hook") and the commit stops; stage the fixes and commit again. Unfixable
  # findings fail the hook too.
  entry: md5lint check --fix --force-exclude
  language: python
  files: \.md5(mesh|anim|camera)$
  require_serial: true
  minimum_pre_commit_version: "3.0.0"
