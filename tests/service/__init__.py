"""The REST service (app/main.py, app/api/): in-process clients, real servers (``test_api_support.Server``)."""
