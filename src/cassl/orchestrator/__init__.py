"""The orchestrator: Algorithm 1 through the node graph (GraphExecutor), its node, and the run's bags."""
