"""The one error a user can cause without a bug: exit code 2 (stdlib only, imported at start-up)."""


class UsageError(Exception):
    """A problem with the command line, a path or a configuration: exit code 2."""
