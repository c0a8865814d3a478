"""The viewer node: the running graph served to Foxglove over its WebSocket protocol."""
