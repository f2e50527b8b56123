"""The application layer (app/) and the project itself: configuration, exclude, suppressions, baselines,
jobs, the docs and their tables, the code's structure and layering, the version, the Dockerfile."""
