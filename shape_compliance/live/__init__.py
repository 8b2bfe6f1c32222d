"""The live view: running topics served to Foxglove over its WebSocket protocol."""
