"""The rules (rules/): every rule's fixtures, the registry and its docs, rule families, pairs, skinning,
tolerances, cascades, caps and internal errors."""
