"""The command line (app/cli.py): in-process through ``tests.helpers.md5lint``, a few tests as real
processes (the console script, closed stdin, a fresh interpreter, serve), and pre-commit."""
