"""The web page: browser tests (headless Chromium) and the API tests of its helper routes."""
