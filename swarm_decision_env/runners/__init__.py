"""Process pools: many independent episodes, and env copies stepped in worker processes."""
