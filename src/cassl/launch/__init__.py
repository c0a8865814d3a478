"""Start a node graph described in YAML: each node its own process, or all in one executor."""
