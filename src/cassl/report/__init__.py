"""The report of a run folder (`cassl report`): its numbers, tables and figures."""
