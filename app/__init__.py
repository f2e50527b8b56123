"""md5lint front ends: the CLI and the REST service. Everything here wires schemas and rules."""
from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("md5lint")
except PackageNotFoundError:  # running from a checkout without install
    __version__ = "0.0.0+local"
