"""``python -m swarm_decision_env.cli ...``: the ``swarm-decision`` command."""

import sys

from swarm_decision_env.cli.app import main

sys.exit(main())
