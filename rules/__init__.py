"""The checks: one module per rule, one registry, one engine. Imports only from ``schemas``."""
