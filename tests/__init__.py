"""md5lint's tests, grouped as the code is (schemas <- rules <- app), plus the front ends.

A package, and so is every folder below it, so that pytest (default import mode) imports each test
module by its dotted name from the repository root (``tests.rules.test_registry``): the folders can
be named as the code's packages (``tests/rules``, ``tests/app``, ``tests/schemas``) without shadowing
them, and two folders can hold modules of the same name.

Shared by every folder: ``tests/paths.py`` (where things are), ``tests/seeds.py`` (the small
hand-written files), ``tests/helpers.py`` (the pipeline and the CLI in-process), ``tests/generate.py``
(generated files), ``tests/mutants.py``, and the fixtures of ``tests/conftest.py``.
"""
