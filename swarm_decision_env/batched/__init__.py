"""Env ticks in one compiled call: a vector env group's copies, or one env."""
