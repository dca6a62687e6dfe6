"""Constants and array layout of the compiled physics backend.

pymunk's space constants as Chipmunk computes them, the robot model's
inverse masses and pair frictions, and the row / column indices of the
engine's struct-of-arrays state, shared by the contact detection
(:mod:`~swarm_decision_env.world.physics.fast_contacts`) and the solver.
"""

from __future__ import annotations

import numpy as np

from swarm_decision_env.core.constants import ROBOT_MASS, ROBOT_RADIUS
from swarm_decision_env.world.physics.pymunk_backend import (
    ROBOT_FRICTION,
    ROBOT_MOMENT,
    WALL_FRICTION,
)

# pymunk's cpSpace defaults (cpSpaceInit): slop 0.1f and bias pow(1.0f - 0.1f, 60), the
# difference taken in C floats.
COLLISION_SLOP = float(np.float32(0.1))
COLLISION_BIAS = float(np.float32(1.0) - np.float32(0.1)) ** 60
COLLISION_PERSISTENCE = 3  # steps an arbiter outlives its last contact

M_INV = 1.0 / ROBOT_MASS
I_INV = 1.0 / ROBOT_MOMENT
ROBOT_PAIR_FRICTION = ROBOT_FRICTION * ROBOT_FRICTION
ROBOT_WALL_FRICTION = ROBOT_FRICTION * WALL_FRICTION
# The pivot joint's mass matrix with both anchors at the centres (k_tensor):
# diag(m_sum / m_sum^2), computed as Chipmunk does.
_M_SUM = 0.0 + M_INV
_PIVOT_K = _M_SUM * (1.0 / (_M_SUM * _M_SUM - 0.0 * 0.0))
# The gear joint's effective moment (ratio 1, the control body's i_inv is 0).
_GEAR_I_SUM = 1.0 / (0.0 * 1.0 + 1.0 * I_INV)
_DBL_MIN = 2.2250738585072014e-308  # CPFLOAT_MIN, cpvnormalize's guard

# Verlet list: robot pairs closer than 2 r + SKIN when it was built; rebuilt once a
# robot has moved SKIN / 2 since, so that no pair can touch unlisted.
SKIN = 0.1
_REACH = 2.0 * ROBOT_RADIUS + SKIN
_EMPTY_STAMP = -(1 << 40)

# Rows of ``dyn`` (float, per robot).
_VX, _VY, _W, _VBX, _VBY, _WB, _CVX, _CVY, _CW, _PJX, _PJY, _GJ, _LX, _LY = range(14)
# Rows of ``robot`` (int, per robot).
_CELL, _ITEM, _TOUCH, _ACTIVE = range(4)
# Rows of ``pair_i`` / ``pair_f``: the list, then the one being built.
_OTHER, _STAMP, _NEXT_OTHER, _NEXT_STAMP = range(4)
_JN_, _JT_, _NEXT_JN, _NEXT_JT = range(4)
# Rows of ``con_i``; columns of ``con_f`` (one row per contact).
_A, _B, _CACHE, _WARM = range(4)
_NX, _NY, _R1X, _R1Y, _R2X, _R2Y, _NMASS, _TMASS, _BIAS, _JBIAS, _JN, _JT, _U = range(13)

# Kernel status codes: done, or which buffer ran out (the caller grows it and resumes).
DONE = 0
_CONTACTS_FULL = 1
_PAIRS_FULL = 2
_SCRATCH_FULL = 3
