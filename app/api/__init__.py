"""The REST and WebSocket API (mounted under /api)."""
