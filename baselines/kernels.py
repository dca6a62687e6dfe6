"""Numba kernels of the strategies: one call per tick advances every robot.

The strategy classes keep each robot's memory in two arrays over robots (an
int64 one and a float64 one, columns ``I_*`` and ``S_*``), the parameters in
one float64 vector (``P_*``); packing keeps the call's dispatch cheap. The
kernels read one observation row per robot and that robot's memory row only,
and write that robot's action row only (the loop body never reads another row:
each robot's action depends on its own observation history alone). The
behaviours are those of :mod:`swarm_decision_env.baselines.primitives`,
written per robot so that a tick costs one compiled call:

- collision avoidance: the env's predicate (the same arithmetic as
  :func:`swarm_decision_env.metrics.avoiding`, so a strategy's avoidance
  counter agrees with the env's ``avoiding`` info), then steer along minus
  the obstacle vector;
- phototaxis / antiphototaxis with the "more than 2 lit sensors, else the last
  light vector" memory;
- diffusion: straight ahead;
- the goal-angle limit of :func:`~swarm_decision_env.baselines.primitives.limit_turn`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from swarm_decision_env.baselines.primitives import (
    clip_goal_angle,
    ground_sample,
    light_row,
    obstacle_row,
)

NEST = 0
ZONE_A = 1
ZONE_B = 2
KEY_A = 0
KEY_B = 1

# Travel cycle (Honey Bee, Stigmergy) states.
GO_TO_ZONE = 0
SAMPLE = 1
RETURN = 2
WAIT = 3
# Division of Labor networker state (samplers use GO_TO_ZONE and SAMPLE).
NETWORK = 2

MODE_HONEY_BEE = 0
MODE_STIGMERGY = 1

# Per-robot integer memory: columns of the (N, I_COLUMNS) int64 array.
I_ZONE, I_STATE, I_COUNT, I_TIMER, I_WAIT, I_LISTEN, I_CYCLES, I_AVOID = range(8)
I_PUTS, I_TICKS, I_HELD = range(8, 11)
I_COLUMNS = 11
# Per-robot float memory: columns of the (N, S_COLUMNS) float64 array.
S_TOTAL, S_BELIEF, S_LIGHT_X, S_LIGHT_Y, S_SUM_A, S_SUM_B, S_COUNT_A, S_COUNT_B = range(8)
S_COLUMNS = 8
# Parameters: entries of the float64 parameter vector.
(P_SAMPLES, P_WAIT_PER_BELIEF, P_LISTEN_FRACTION, P_WAIT_FIXED, P_UPDATE_TICK, P_WEIGHT,
 P_TIE_NO_GROUP, P_DIFFUSION_SPEED, P_TAXIS_SPEED, P_AVOIDANCE_SPEED, P_MAX_ANGLE,
 P_AVOID_LENGTH, P_AVOID_ANGLE, P_MODE, P_READ_EVERY, P_FIRST_PUT_ZERO,
 P_COS_MAX_ANGLE, P_SIN_MAX_ANGLE) = range(18)  # fmt: skip
P_COUNT = 18
# Columns of the (N, 3 + K) float64 action output: move x, move y, belief, then
# put_value[K]; broadcast tags, put / get masks and opinions have arrays of their own.
A_MOVE_X, A_MOVE_Y, A_BELIEF, A_VALUE = range(4)

# Observation field offsets passed to the kernels, in this order.
FIELD_ORDER = ("proximity", "light", "ground", "beacon", "radio_count", "radio_mean",
               "stig_known", "stig_value")  # fmt: skip
O_PROX, O_LIGHT, O_GROUND, O_BEACON, O_RCOUNT, O_RMEAN, O_KNOWN, O_VALUE = range(8)


@njit(cache=True, inline="always")
def _heard_zone(obs: np.ndarray, i: int, off: np.ndarray) -> int:
    # argmax of the one-hot beacon field (first maximum, as np.argmax).
    b = off[O_BEACON]
    best = 0
    for z in range(1, 3):
        if obs[i, b + z] > obs[i, b + best]:
            best = z
    return best


@njit(cache=True, inline="always")
def _update_light(obs: np.ndarray, i: int, off: np.ndarray, mem: np.ndarray) -> None:
    o = off[O_LIGHT]
    mem[i, S_LIGHT_X], mem[i, S_LIGHT_Y] = light_row(
        obs[i, o : o + 8], mem[i, S_LIGHT_X], mem[i, S_LIGHT_Y]
    )


@njit(cache=True, inline="always")
def _avoiding(
    obs: np.ndarray, i: int, off: np.ndarray, par: np.ndarray
) -> tuple[bool, float, float]:
    # The env's predicate on robot i's proximity row: (flag, obstacle vector).
    o = off[O_PROX]
    return obstacle_row(obs[i, o : o + 8], par[P_AVOID_LENGTH], par[P_AVOID_ANGLE])


@njit(cache=True, inline="always")
def _drive(
    obs: np.ndarray, i: int, off: np.ndarray, par: np.ndarray, to_zone: bool, zone: int,
    here: int, mem: np.ndarray, imem: np.ndarray, out: np.ndarray, avoid_now: np.ndarray,
) -> None:  # fmt: skip
    flag, ox, oy = _avoiding(obs, i, off, par)
    avoid_now[i] = flag
    if flag:
        imem[i, I_AVOID] += 1
        norm = math.hypot(ox, oy)
        speed = par[P_AVOIDANCE_SPEED]
        gx = -ox / norm * speed if norm > 0.0 else 0.0
        gy = -oy / norm * speed if norm > 0.0 else 0.0
    else:
        arrived = here == zone if to_zone else here == NEST
        if arrived:
            gx = par[P_DIFFUSION_SPEED]
            gy = 0.0
        else:
            # Zone A lies towards the light: go there with phototaxis, to B against it;
            # back to the nest: from A against the light, from B towards it.
            toward = (zone == ZONE_A) if to_zone else (here == ZONE_B)
            sign = par[P_TAXIS_SPEED] if toward else -par[P_TAXIS_SPEED]
            gx = sign * mem[i, S_LIGHT_X]
            gy = sign * mem[i, S_LIGHT_Y]
    if par[P_MAX_ANGLE] >= 0.0:
        gx, gy = clip_goal_angle(gx, gy, par[P_COS_MAX_ANGLE], par[P_SIN_MAX_ANGLE])
    out[i, A_MOVE_X] = gx
    out[i, A_MOVE_Y] = gy


@njit(cache=True, inline="always")
def _aggregate(obs: np.ndarray, i: int, off: np.ndarray, key: int) -> float:
    # The local replica's value of ``key``; an unknown key reads 0.0.
    if obs[i, off[O_KNOWN] + key] > 0.5:
        return float(obs[i, off[O_VALUE] + key])
    return 0.0


@njit(cache=True, inline="always")
def _sample(obs: np.ndarray, i: int, off: np.ndarray, imem: np.ndarray, mem: np.ndarray) -> None:
    # Add one ground sample: the mean of the 4 ground sensors.
    o = off[O_GROUND]
    imem[i, I_COUNT] += 1
    mem[i, S_TOTAL] += ground_sample(obs[i, o : o + 4])


@njit(cache=True, inline="always")
def _clear_row(
    out: np.ndarray, bc: np.ndarray, put: np.ndarray, get: np.ndarray, i: int
) -> None:  # fmt: skip
    for c in range(out.shape[1]):
        out[i, c] = 0.0
    bc[i] = 0
    for k in range(put.shape[1]):
        put[i, k] = False
        get[i, k] = False


@njit(cache=True)
def travel_cycle_step(
    obs: np.ndarray, off: np.ndarray, par: np.ndarray, keys: int,
    imem: np.ndarray, mem: np.ndarray, out: np.ndarray, bc: np.ndarray, put: np.ndarray,
    get: np.ndarray, opinion: np.ndarray, avoid_now: np.ndarray,
) -> None:  # fmt: skip
    """Advance the go / sample / return / wait cycle of every robot by one tick.

    ``par[P_MODE]`` picks the wait: Honey Bee (W_T = round(wait_per_belief *
    belief) ticks broadcasting {belief, zone}, listening in the last
    listen_fraction, deciding on the mean beliefs heard) or Stigmergy
    (W_T = wait_fixed, put x + weight (belief - x) at ``update_tick``, follow
    the larger aggregate). ``imem`` / ``mem`` are the robots' memories (one
    row each); the action rows go to ``out`` (move, belief, put values),
    ``bc``, ``put``, ``get``, ``opinion``, and ``avoid_now`` gets the tick's
    avoidance flags.
    """
    n = obs.shape[0]
    honey_bee = int(par[P_MODE]) == MODE_HONEY_BEE
    samples = int(par[P_SAMPLES])
    wait_fixed = int(par[P_WAIT_FIXED])
    update_tick = int(par[P_UPDATE_TICK])
    value0 = A_VALUE
    for i in range(n):
        here = _heard_zone(obs, i, off)
        _update_light(obs, i, off, mem)
        _clear_row(out, bc, put, get, i)
        z = imem[i, I_ZONE]
        if imem[i, I_STATE] == GO_TO_ZONE and here == z:
            imem[i, I_STATE] = SAMPLE
        if imem[i, I_STATE] == SAMPLE and here == z:
            _sample(obs, i, off, imem, mem)
            if imem[i, I_COUNT] >= samples:
                mem[i, S_BELIEF] = mem[i, S_TOTAL] / imem[i, I_COUNT]
                imem[i, I_COUNT] = 0
                mem[i, S_TOTAL] = 0.0
                imem[i, I_STATE] = RETURN
        if imem[i, I_STATE] == RETURN and here == NEST:
            imem[i, I_STATE] = WAIT
            imem[i, I_TIMER] = 0
            if honey_bee:
                w = max(int(np.rint(par[P_WAIT_PER_BELIEF] * mem[i, S_BELIEF])), 1)
                imem[i, I_WAIT] = w
                imem[i, I_LISTEN] = w - int(np.rint(par[P_LISTEN_FRACTION] * w))
                for c in range(S_SUM_A, S_COUNT_B + 1):
                    mem[i, c] = 0.0
            else:
                imem[i, I_WAIT] = wait_fixed
        if imem[i, I_STATE] == WAIT:
            t = imem[i, I_TIMER]
            finished = t >= imem[i, I_WAIT]
            belief = mem[i, S_BELIEF]
            if honey_bee:
                # Listen in the last L ticks: wait ticks W_T - L < t <= W_T read the
                # broadcasts sent in ticks W_T - L .. W_T - 1 (an observation holds
                # what was heard during the previous tick).
                if t > imem[i, I_LISTEN]:
                    for tag in range(2):
                        heard = float(obs[i, off[O_RCOUNT] + tag])
                        mem[i, S_COUNT_A + tag] += heard
                        mem[i, S_SUM_A + tag] += heard * float(obs[i, off[O_RMEAN] + tag])
                if not finished:
                    bc[i] = z
                    out[i, A_BELIEF] = belief
                else:
                    own_a = 1.0 if z == ZONE_A else 0.0
                    own_b = 1.0 if z == ZONE_B else 0.0
                    ca = mem[i, S_COUNT_A] + own_a
                    cb = mem[i, S_COUNT_B] + own_b
                    ma = (mem[i, S_SUM_A] + own_a * belief) / ca if ca > 0 else 0.0
                    mb = (mem[i, S_SUM_B] + own_b * belief) / cb if cb > 0 else 0.0
                    if z == ZONE_A and mb > ma:
                        imem[i, I_ZONE] = ZONE_B
                    elif z == ZONE_B and ma > mb:
                        imem[i, I_ZONE] = ZONE_A
            else:
                if not finished and t == update_tick and z != NEST:
                    key = KEY_A if z == ZONE_A else KEY_B
                    x = _aggregate(obs, i, off, key)
                    get[i, key] = True
                    put[i, key] = True
                    out[i, value0 + key] = x + par[P_WEIGHT] * (belief - x)
                if finished:
                    get[i, KEY_A] = True
                    get[i, KEY_B] = True
                    agg_a = _aggregate(obs, i, off, KEY_A)
                    agg_b = _aggregate(obs, i, off, KEY_B)
                    if par[P_TIE_NO_GROUP] > 0.0:
                        imem[i, I_ZONE] = NEST
                    if agg_a > agg_b:
                        imem[i, I_ZONE] = ZONE_A
                    elif agg_b > agg_a:
                        imem[i, I_ZONE] = ZONE_B
            if finished:
                imem[i, I_CYCLES] += 1
                if imem[i, I_ZONE] == NEST:  # in no group (tie bug flag): wait again
                    imem[i, I_TIMER] = 0
                    imem[i, I_WAIT] = wait_fixed
                else:
                    imem[i, I_STATE] = GO_TO_ZONE
            else:
                imem[i, I_TIMER] += 1
        state = imem[i, I_STATE]
        to_zone = state == GO_TO_ZONE or state == SAMPLE
        _drive(obs, i, off, par, to_zone, imem[i, I_ZONE], here, mem, imem, out, avoid_now)
        opinion[i] = imem[i, I_ZONE]


@njit(cache=True)
def division_of_labor_step(
    obs: np.ndarray, off: np.ndarray, par: np.ndarray, keys: int,
    imem: np.ndarray, mem: np.ndarray, out: np.ndarray, bc: np.ndarray, put: np.ndarray,
    get: np.ndarray, opinion: np.ndarray, avoid_now: np.ndarray,
) -> None:  # fmt: skip
    """Advance every sampler and networker of Division of Labor by one tick."""
    n = obs.shape[0]
    samples = int(par[P_SAMPLES])
    read_every = int(par[P_READ_EVERY])
    first_put_zero = par[P_FIRST_PUT_ZERO] > 0.0
    value0 = A_VALUE
    for i in range(n):
        here = _heard_zone(obs, i, off)
        _update_light(obs, i, off, mem)
        _clear_row(out, bc, put, get, i)
        z = imem[i, I_ZONE]
        agg_a = _aggregate(obs, i, off, KEY_A)
        agg_b = _aggregate(obs, i, off, KEY_B)
        reading = False
        if imem[i, I_STATE] == GO_TO_ZONE and here == z:
            imem[i, I_STATE] = SAMPLE
        if imem[i, I_STATE] == SAMPLE and here == z:
            _sample(obs, i, off, imem, mem)
            if imem[i, I_COUNT] >= samples:
                belief = mem[i, S_TOTAL] / imem[i, I_COUNT]
                mem[i, S_BELIEF] = belief
                imem[i, I_COUNT] = 0
                mem[i, S_TOTAL] = 0.0
                key = KEY_A if z == ZONE_A else KEY_B
                x = agg_a if key == KEY_A else agg_b
                value = x + par[P_WEIGHT] * (belief - x)
                if first_put_zero and imem[i, I_PUTS] == 0:
                    value = 0.0
                put[i, key] = True
                out[i, value0 + key] = value
                imem[i, I_PUTS] += 1
                if key == KEY_A:  # the own replica holds the new value after the put
                    agg_a = value
                else:
                    agg_b = value
                reading = True
        if imem[i, I_STATE] == NETWORK and imem[i, I_TICKS] % read_every == 0:
            reading = True
        if reading:
            get[i, KEY_A] = True
            get[i, KEY_B] = True
            if agg_a > agg_b:
                imem[i, I_HELD] = ZONE_A
            elif agg_b > agg_a:
                imem[i, I_HELD] = ZONE_B
        imem[i, I_TICKS] += 1
        to_zone = imem[i, I_STATE] != NETWORK
        _drive(obs, i, off, par, to_zone, z, here, mem, imem, out, avoid_now)
        opinion[i] = imem[i, I_HELD]
