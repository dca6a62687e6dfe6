"""The simulator core: arena, physics, sensing and the radio, stepped a tick at a time.

The world knows no task: no reward, termination or agent names. Its parts are
subpackages (``physics``, ``sensing``, ``comms``) over the arena geometry,
placement, the drive and the neighbour grid; :mod:`~swarm_decision_env.world.tick_kernels`
groups their kernels into the tick's compiled calls and
:class:`~swarm_decision_env.world.simulator.World` steps them.
"""
