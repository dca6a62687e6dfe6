"""The ``swarm-decision`` command: one subcommand per job, and the ``--set`` values.

The framework only: each subcommand lives beside what it runs
(``baselines.commands``, ``training.commands``, ``study.commands``), registers
itself with :func:`~swarm_decision_env.cli.app.add_command` and is imported by
name when it is called, so ``--help`` needs the core package alone.
"""

from swarm_decision_env.cli.app import main

__all__ = ["main"]
