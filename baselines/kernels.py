"""Numba kernels of the strategies: one call per tick advances every robot.

The strategy classes keep each robot's memory in two arrays over robots (an
int64 one and a float64 one, columns ``I_*`` and ``S_*``), the parameters in
one float64 vector (``P_*``); packing keeps the call's dispatch cheap. The
kernels read one observation row per robot and that robot's memory row only,
and write that robot's action row only (the loop body never reads another row:
each robot's action depends on its own observation history alone).

The kernels follow the study's Buzz scripts tick by tick (``docs/baselines.md``
has the state tables). The motion calls are the scripts':

- ``explore``: collision avoidance (the env's predicate, the same arithmetic
  as :func:`swarm_decision_env.world.sensing.avoidance.avoiding`, so a strategy's avoidance
  counter agrees with the env's ``avoiding`` info), else straight ahead;
- ``follow(sign)``: collision avoidance, else phototaxis (sign +1) or
  antiphototaxis (-1) along the summed light vector when more than 2 light
  sensors read non-zero, remembering that goal (in the robot's own frame, sign
  included); with too few lit sensors the remembered goal is driven as it is,
  and a robot that never had one creeps straight ahead at ``creep_speed``;
- ``hold``: the ticks on which a script changes group without calling ``goto``
  drive the previous tick's goal again (the wheels keep their command).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from swarm_decision_env.baselines.primitives import (
    clip_goal_angle,
    ground_sample,
    obstacle_row,
    taxis_row,
)
from swarm_decision_env.core.constants import KEY_A, KEY_B, ZONE_A, ZONE_B, ZONE_NEST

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
I_PUTS, I_TICKS, I_HELD, I_TAG, I_LISTENING, I_UPDATED = range(8, 14)
I_COLUMNS = 14
# Per-robot float memory: columns of the (N, S_COLUMNS) float64 array.
S_TOTAL, S_BELIEF, S_LIGHT_X, S_LIGHT_Y, S_SUM_A, S_SUM_B, S_COUNT_A, S_COUNT_B = range(8)
S_GOAL_X, S_GOAL_Y, S_OWN, S_OTHER = range(8, 12)
S_COLUMNS = 12
# Parameters: entries of the float64 parameter vector.
(P_SAMPLES, P_WAIT_PER_BELIEF, P_LISTEN_PER_BELIEF, P_WAIT_FIXED, P_UPDATE_TICK, P_WEIGHT,
 P_TIE_NO_GROUP, P_DIFFUSION_SPEED, P_TAXIS_SPEED, P_AVOIDANCE_SPEED, P_MAX_ANGLE,
 P_AVOID_LENGTH, P_AVOID_ANGLE, P_MODE, P_READ_EVERY, P_FIRST_PUT_ZERO,
 P_COS_MAX_ANGLE, P_SIN_MAX_ANGLE, P_CREEP_SPEED, P_TIE_RESET) = range(20)  # fmt: skip
P_COUNT = 20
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
def _set_goal(i: int, gx: float, gy: float, par: np.ndarray, mem: np.ndarray,
              out: np.ndarray) -> None:  # fmt: skip
    # The tick's goal; remembered for a later ``hold``.
    if par[P_MAX_ANGLE] >= 0.0:
        gx, gy = clip_goal_angle(gx, gy, par[P_COS_MAX_ANGLE], par[P_SIN_MAX_ANGLE])
    mem[i, S_GOAL_X] = gx
    mem[i, S_GOAL_Y] = gy
    out[i, A_MOVE_X] = gx
    out[i, A_MOVE_Y] = gy


@njit(cache=True, inline="always")
def _predicate(
    obs: np.ndarray, i: int, off: np.ndarray, par: np.ndarray, imem: np.ndarray,
    avoid_now: np.ndarray,
) -> tuple[bool, float, float]:  # fmt: skip
    # The env's avoidance predicate on robot i's proximity row, recorded and counted.
    o = off[O_PROX]
    flag, ox, oy = obstacle_row(obs[i, o : o + 8], par[P_AVOID_LENGTH], par[P_AVOID_ANGLE])
    avoid_now[i] = flag
    if flag:
        imem[i, I_AVOID] += 1
    return flag, ox, oy


@njit(cache=True, inline="always")
def _avoid(
    obs: np.ndarray, i: int, off: np.ndarray, par: np.ndarray, mem: np.ndarray,
    imem: np.ndarray, out: np.ndarray, avoid_now: np.ndarray,
) -> bool:  # fmt: skip
    # If the predicate holds, steer along minus the obstacle vector.
    flag, ox, oy = _predicate(obs, i, off, par, imem, avoid_now)
    if flag:
        norm = math.hypot(ox, oy)
        speed = par[P_AVOIDANCE_SPEED]
        _set_goal(i, -ox / norm * speed, -oy / norm * speed, par, mem, out)
    return flag


@njit(cache=True, inline="always")
def _explore(
    obs: np.ndarray, i: int, off: np.ndarray, par: np.ndarray, mem: np.ndarray,
    imem: np.ndarray, out: np.ndarray, avoid_now: np.ndarray,
) -> None:  # fmt: skip
    # The scripts' explore_avoid: avoidance, else straight ahead.
    if not _avoid(obs, i, off, par, mem, imem, out, avoid_now):
        _set_goal(i, par[P_DIFFUSION_SPEED], 0.0, par, mem, out)


@njit(cache=True, inline="always")
def _follow(
    obs: np.ndarray, i: int, off: np.ndarray, par: np.ndarray, sign: float, mem: np.ndarray,
    imem: np.ndarray, out: np.ndarray, avoid_now: np.ndarray,
) -> None:  # fmt: skip
    # The scripts' follow_avoid(sign): avoidance, else (anti)phototaxis with memory.
    if _avoid(obs, i, off, par, mem, imem, out, avoid_now):
        return
    o = off[O_LIGHT]
    ok, gx, gy = taxis_row(obs[i, o : o + 8], sign * par[P_TAXIS_SPEED])
    if ok:
        mem[i, S_LIGHT_X] = gx
        mem[i, S_LIGHT_Y] = gy
    elif mem[i, S_LIGHT_X] != 0.0 or mem[i, S_LIGHT_Y] != 0.0:
        gx = mem[i, S_LIGHT_X]
        gy = mem[i, S_LIGHT_Y]
    else:
        gx = par[P_CREEP_SPEED]
        gy = 0.0
    _set_goal(i, gx, gy, par, mem, out)


@njit(cache=True, inline="always")
def _hold(
    obs: np.ndarray, i: int, off: np.ndarray, par: np.ndarray, mem: np.ndarray,
    imem: np.ndarray, out: np.ndarray, avoid_now: np.ndarray,
) -> None:  # fmt: skip
    # A tick without a goto: the previous goal again. The avoidance flag and
    # counter still follow the env's predicate, so they keep matching its
    # ``avoiding`` info (the scripts' own counter skips these few ticks).
    _predicate(obs, i, off, par, imem, avoid_now)
    out[i, A_MOVE_X] = mem[i, S_GOAL_X]
    out[i, A_MOVE_Y] = mem[i, S_GOAL_Y]


@njit(cache=True, inline="always")
def _taxis_sign(zone: int) -> float:
    # Zone A lies towards the light (phototaxis), zone B away from it.
    return 1.0 if zone == ZONE_A else -1.0


@njit(cache=True, inline="always")
def _aggregate(obs: np.ndarray, i: int, off: np.ndarray, key: int) -> float:
    # The local replica's value of ``key``; an unknown key reads 0.0.
    if obs[i, off[O_KNOWN] + key] > 0.5:
        return float(obs[i, off[O_VALUE] + key])
    return 0.0


@njit(cache=True, inline="always")
def _known(obs: np.ndarray, i: int, off: np.ndarray, key: int) -> bool:
    return obs[i, off[O_KNOWN] + key] > 0.5


@njit(cache=True, inline="always")
def _sample(obs: np.ndarray, i: int, off: np.ndarray, imem: np.ndarray, mem: np.ndarray) -> None:
    # Add one ground sample: the mean of the 4 ground sensors.
    o = off[O_GROUND]
    imem[i, I_COUNT] += 1
    mem[i, S_TOTAL] += ground_sample(obs[i, o : o + 4])


@njit(cache=True, inline="always")
def _sampling_tick(
    obs: np.ndarray, i: int, off: np.ndarray, par: np.ndarray, mem: np.ndarray,
    imem: np.ndarray, out: np.ndarray, avoid_now: np.ndarray,
) -> bool:  # fmt: skip
    # An explorer's tick in its zone: explore and take one sample. True when the
    # S_T-th sample is in: the batch mean is then in S_BELIEF and the batch cleared.
    _explore(obs, i, off, par, mem, imem, out, avoid_now)
    _sample(obs, i, off, imem, mem)
    if imem[i, I_COUNT] < int(par[P_SAMPLES]):
        return False
    mem[i, S_BELIEF] = mem[i, S_TOTAL] / imem[i, I_COUNT]
    imem[i, I_COUNT] = 0
    mem[i, S_TOTAL] = 0.0
    return True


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


@njit(cache=True, inline="always")
def _listen(obs: np.ndarray, i: int, off: np.ndarray, mem: np.ndarray) -> None:
    # Add this tick's broadcasts (sent last tick) to the listen window's sums.
    for tag in range(2):
        heard = float(obs[i, off[O_RCOUNT] + tag])
        mem[i, S_COUNT_A + tag] += heard
        mem[i, S_SUM_A + tag] += heard * float(obs[i, off[O_RMEAN] + tag])


@njit(cache=True, inline="always")
def _honey_bee_decision(i: int, imem: np.ndarray, mem: np.ndarray) -> None:
    # Compare the mean belief heard per zone (own belief counted for its zone);
    # switch if the other zone's is larger, keep the zone sampled on a tie.
    z = imem[i, I_TAG]
    belief = mem[i, S_BELIEF]
    own_a = 1.0 if z == ZONE_A else 0.0
    own_b = 1.0 if z == ZONE_B else 0.0
    ca = mem[i, S_COUNT_A] + own_a
    cb = mem[i, S_COUNT_B] + own_b
    ma = (mem[i, S_SUM_A] + own_a * belief) / ca if ca > 0 else 0.0
    mb = (mem[i, S_SUM_B] + own_b * belief) / cb if cb > 0 else 0.0
    if ma > mb:
        imem[i, I_ZONE] = ZONE_A
    elif mb > ma:
        imem[i, I_ZONE] = ZONE_B
    else:
        imem[i, I_ZONE] = z
    for c in range(S_SUM_A, S_COUNT_B + 1):
        mem[i, c] = 0.0


@njit(cache=True)
def travel_cycle_step(
    obs: np.ndarray, off: np.ndarray, par: np.ndarray, keys: int,
    imem: np.ndarray, mem: np.ndarray, out: np.ndarray, bc: np.ndarray, put: np.ndarray,
    get: np.ndarray, opinion: np.ndarray, avoid_now: np.ndarray,
) -> None:  # fmt: skip
    """Advance the follow / explore / nest / decide cycle of every robot by one tick.

    The scripts' groups: GO_TO_ZONE (followers: taxis to the assigned zone,
    leave on hearing its beacon), SAMPLE (explorers: diffuse and take one
    sample a tick while the zone's beacon is heard, back to following if it is
    lost; after S_T samples the belief is their mean), RETURN (nesters: taxis
    away from the zone heard; on the first tick with no beacon they become
    decision makers) and WAIT (decision makers: the timer counts up first, they
    diffuse, and one who hears a beacon is a nester again with its timer kept).

    ``par[P_MODE]`` picks the decision makers' job. Honey Bee: broadcast
    {belief, zone sampled} every tick; from timer int(wait_per_belief * b) -
    int(listen_per_belief * b) + 1 on, listen (what is heard from the next tick
    on, nesting included); at timer int(wait_per_belief * b) + 1 compare the
    mean beliefs heard per zone. Stigmergy: at timer ``update_tick`` + 1 get the
    own zone's aggregate x and put x + weight (b - x); at timer ``wait_fixed`` +
    1 get both and follow the larger. ``imem`` / ``mem`` are the robots'
    memories (one row each); the action rows go to ``out`` (move, belief, put
    values), ``bc``, ``put``, ``get``, ``opinion``, and ``avoid_now`` gets the
    tick's avoidance flags.
    """
    n = obs.shape[0]
    honey_bee = int(par[P_MODE]) == MODE_HONEY_BEE
    wait_fixed = int(par[P_WAIT_FIXED])
    update_tick = int(par[P_UPDATE_TICK])
    value0 = A_VALUE
    for i in range(n):
        here = _heard_zone(obs, i, off)
        _clear_row(out, bc, put, get, i)
        if imem[i, I_LISTENING] == 1:
            _listen(obs, i, off, mem)
        z = imem[i, I_ZONE]
        state = imem[i, I_STATE]
        if state == GO_TO_ZONE:
            _follow(obs, i, off, par, _taxis_sign(z), mem, imem, out, avoid_now)
            if here == z:
                imem[i, I_STATE] = SAMPLE
        elif state == SAMPLE:
            if here == z:
                if _sampling_tick(obs, i, off, par, mem, imem, out, avoid_now):
                    imem[i, I_TAG] = z
                    imem[i, I_STATE] = RETURN
            else:
                imem[i, I_STATE] = GO_TO_ZONE
                _hold(obs, i, off, par, mem, imem, out, avoid_now)
        elif state == RETURN:
            if here == ZONE_NEST:
                imem[i, I_STATE] = WAIT
                _hold(obs, i, off, par, mem, imem, out, avoid_now)
            else:
                # Away from the zone heard: from A against the light, from B towards it.
                _follow(obs, i, off, par, -_taxis_sign(here), mem, imem, out, avoid_now)
        elif state == WAIT:
            imem[i, I_TIMER] += 1
            t = imem[i, I_TIMER]
            _explore(obs, i, off, par, mem, imem, out, avoid_now)
            if here != ZONE_NEST:
                imem[i, I_STATE] = RETURN  # the rest of the tick still runs
            belief = mem[i, S_BELIEF]
            decided = False
            if honey_bee:
                w = int(par[P_WAIT_PER_BELIEF] * belief)
                listen = w - int(par[P_LISTEN_PER_BELIEF] * belief)
                bc[i] = imem[i, I_TAG]
                out[i, A_BELIEF] = belief
                if t > listen:
                    imem[i, I_LISTENING] = 1
                if t > w:
                    _honey_bee_decision(i, imem, mem)
                    imem[i, I_LISTENING] = 0
                    decided = True
            else:
                if t > update_tick and imem[i, I_UPDATED] == 0 and z != ZONE_NEST:
                    key = KEY_A if z == ZONE_A else KEY_B
                    x = _aggregate(obs, i, off, key)
                    get[i, key] = True
                    put[i, key] = True
                    out[i, value0 + key] = x + par[P_WEIGHT] * (belief - x)
                    imem[i, I_UPDATED] = 1
                if t > wait_fixed:
                    get[i, KEY_A] = True
                    get[i, KEY_B] = True
                    agg_a = _aggregate(obs, i, off, KEY_A)
                    agg_b = _aggregate(obs, i, off, KEY_B)
                    if par[P_TIE_NO_GROUP] > 0.0:
                        imem[i, I_ZONE] = ZONE_NEST
                    if agg_a > agg_b:
                        imem[i, I_ZONE] = ZONE_A
                    elif agg_b > agg_a:
                        imem[i, I_ZONE] = ZONE_B
                    imem[i, I_UPDATED] = 0
                    decided = True
            if decided:
                imem[i, I_CYCLES] += 1
                imem[i, I_TIMER] = 0
                if imem[i, I_ZONE] == ZONE_NEST:  # in no group (tie bug flag): wait again
                    imem[i, I_STATE] = WAIT
                else:
                    imem[i, I_STATE] = GO_TO_ZONE
        opinion[i] = imem[i, I_ZONE]


@njit(cache=True)
def division_of_labor_step(
    obs: np.ndarray, off: np.ndarray, par: np.ndarray, keys: int,
    imem: np.ndarray, mem: np.ndarray, out: np.ndarray, bc: np.ndarray, put: np.ndarray,
    get: np.ndarray, opinion: np.ndarray, avoid_now: np.ndarray,
) -> None:  # fmt: skip
    """Advance every sampler and networker of Division of Labor by one tick.

    Samplers follow their zone's taxis until they hear its beacon, then
    diffuse there taking one sample a tick (back to following if the beacon is
    lost). At every S_T-th sample, with b the batch mean: the sampler's own
    running estimate x (0 at first) becomes x + weight (b - x) and is put to
    its zone's key; its opinion becomes its own zone if x is at least the other
    key's value (the replica's, or the last one read), else the other zone.
    With ``first_put_zero`` the update is skipped while the replica does not
    know the own key yet, so a first put then writes 0.0. Networkers diffuse in
    the nest and every ``read_every`` ticks get both keys and hold the zone of
    the larger (a tie keeps the opinion, or with ``networker_tie_reset``
    resets it to undecided); one that hears a beacon follows the taxis back to
    the nest, reading nothing until it hears none.
    """
    n = obs.shape[0]
    read_every = int(par[P_READ_EVERY])
    first_put_zero = par[P_FIRST_PUT_ZERO] > 0.0
    tie_reset = par[P_TIE_RESET] > 0.0
    value0 = A_VALUE
    for i in range(n):
        here = _heard_zone(obs, i, off)
        _clear_row(out, bc, put, get, i)
        z = imem[i, I_ZONE]
        state = imem[i, I_STATE]
        if state == GO_TO_ZONE:
            if z == ZONE_NEST:  # a networker steering back from a zone
                _follow(obs, i, off, par, -_taxis_sign(imem[i, I_TAG]), mem, imem, out,
                        avoid_now)  # fmt: skip
                if here == ZONE_NEST:
                    imem[i, I_STATE] = NETWORK
            else:
                _follow(obs, i, off, par, _taxis_sign(z), mem, imem, out, avoid_now)
                if here == z:
                    imem[i, I_STATE] = SAMPLE
        elif state == SAMPLE:
            if here == z:
                if _sampling_tick(obs, i, off, par, mem, imem, out, avoid_now):
                    belief = mem[i, S_BELIEF]
                    key = KEY_A if z == ZONE_A else KEY_B
                    other = KEY_B if key == KEY_A else KEY_A
                    if not (first_put_zero and not _known(obs, i, off, key)):
                        mem[i, S_OWN] += par[P_WEIGHT] * (belief - mem[i, S_OWN])
                    put[i, key] = True
                    out[i, value0 + key] = mem[i, S_OWN]
                    imem[i, I_PUTS] += 1
                    get[i, key] = True
                    get[i, other] = True
                    if _known(obs, i, off, other):
                        mem[i, S_OTHER] = _aggregate(obs, i, off, other)
                    if mem[i, S_OWN] >= mem[i, S_OTHER]:
                        imem[i, I_HELD] = z
                    else:
                        imem[i, I_HELD] = ZONE_B if z == ZONE_A else ZONE_A
            else:
                imem[i, I_STATE] = GO_TO_ZONE
                _hold(obs, i, off, par, mem, imem, out, avoid_now)
        else:  # NETWORK
            if here != ZONE_NEST:
                imem[i, I_STATE] = GO_TO_ZONE
                imem[i, I_TAG] = here
                _hold(obs, i, off, par, mem, imem, out, avoid_now)
            else:
                _explore(obs, i, off, par, mem, imem, out, avoid_now)
                if imem[i, I_TICKS] % read_every == 0:
                    get[i, KEY_A] = True
                    get[i, KEY_B] = True
                    agg_a = _aggregate(obs, i, off, KEY_A)
                    agg_b = _aggregate(obs, i, off, KEY_B)
                    if agg_a > agg_b:
                        imem[i, I_HELD] = ZONE_A
                    elif agg_b > agg_a:
                        imem[i, I_HELD] = ZONE_B
                    elif tie_reset:
                        imem[i, I_HELD] = ZONE_NEST
                imem[i, I_TICKS] += 1
        opinion[i] = imem[i, I_HELD]
