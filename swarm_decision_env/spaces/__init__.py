"""What crosses the boundary between the robots and their policies: actions, observations, state.

The layouts only (named fields and their packing), with no world: the world
reads a :class:`~swarm_decision_env.spaces.actions.SwarmAction` each tick, the
env packs readings into the :class:`~swarm_decision_env.spaces.observation.ObservationLayout`.
"""
