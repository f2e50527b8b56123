"""The web page: browser tests (headless Chromium) and the API tests of its helper routes.

A package, so that its conftest is imported as ``browser.conftest`` and never shadows
``tests/conftest.py``, which other test modules import as ``conftest``."""
