"""Whole-corpus runs (../shared/corpus or $MD5LINT_CORPUS) and robustness against mutated inputs."""
