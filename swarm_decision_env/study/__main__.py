"""``python -m swarm_decision_env.study sweep|plot|report ...``."""

from __future__ import annotations

import sys

from swarm_decision_env.study.commands import main

sys.exit(main())
