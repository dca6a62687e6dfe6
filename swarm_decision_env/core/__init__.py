"""The vocabulary every layer shares: constants and codes, value checks, quirks, the kernel cache.

Nothing here imports another part of the package, and nothing here defines a
compiled kernel, so :mod:`swarm_decision_env.core.jit_cache` can point numba's
cache before any kernel exists.
"""
