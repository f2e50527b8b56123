"""The REST service: routes, dependencies, errors (RFC 9457) and the upload limit."""
