"""Rigid-body physics of the swarm: the pymunk reference backend and its compiled twin."""
