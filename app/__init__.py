"""md5lint front ends: the CLI and the REST service. Everything here wires schemas and rules."""

# Kept in step with pyproject.toml by tests/app/test_version.py (importlib.metadata costs ~20 ms at start-up).
__version__ = "0.1.0"
