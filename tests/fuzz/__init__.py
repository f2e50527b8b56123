"""The fuzzing harness (``harness.py``, also bench/fuzz.py's engine), its bounded run and its regressions."""
