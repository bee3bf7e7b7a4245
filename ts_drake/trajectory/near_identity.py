"""Feasible desired trajectories: a near-identity diffeomorphism (NID) tracker
forward-simulated along a carrot that moves on the Hermite path.

The NID controller (Olfati-Saber 2002, as used by the paper's authors) tracks
the point p = q + lambda R(theta) e1 a small distance lambda ahead of the robot,
which removes the nonholonomic singularity. With the dynamic extension (inputs
are accelerations), p'' = R [v' + lambda'' - lambda w^2 ; lambda' w + lambda w' + w (v + lambda')],
so a PD law on p with the carrot's acceleration as feedforward gives (v', w').
Velocities and accelerations are saturated, so the output is feasible by
construction.
"""

import math
from dataclasses import dataclass

import numpy as np

from ts_drake.ranges import closed, positive


@dataclass
class NearIdentityConfig:
    # Proportional gain on the lambda-point position error [1/s^2].
    c_p: float = 0.5
    # Derivative gain on the lambda-point velocity error [1/s].
    c_d: float = 30.0
    # Rate at which lambda converges to epsilon [1/s].
    c_lambda: float = 1.0
    # Final look-ahead distance of the tracked point [m].
    epsilon: float = 0.05
    # Initial look-ahead distance [m].
    lambda0: float = 0.1
    # Saturations: speed [m/s], turn rate [rad/s], acceleration [m/s^2], turn acceleration [rad/s^2].
    v_max: float = 2.0
    w_max: float = 0.5
    a_max: float = 0.55
    wdot_max: float = 1.78
    # Integration step of the forward simulation [s].
    time_step: float = 0.002
    # The range of each number (ts_drake/ranges.py).
    RANGES = {
        "c_p": positive(100, " 1/s^2"), "c_d": positive(500, " 1/s"), "c_lambda": positive(100, " 1/s"),
        "epsilon": positive(1, " m"), "lambda0": positive(1, " m"), "v_max": positive(5, " m/s"),
        "w_max": positive(10, " rad/s"), "a_max": positive(20, " m/s^2"), "wdot_max": positive(100, " rad/s^2"),
        "time_step": closed(0.0005, 0.01, " s"),  # the forward simulation is a Python loop: 1e-7 s took 97 GiB
    }


def _carrot(path, speed, s0, times):
    """Carrot position, velocity and acceleration on a time grid (numerical derivatives)."""
    h = 1e-3
    s = lambda t: np.minimum(s0 + speed * t, path.length)  # noqa: E731
    p = path.position(s(times))
    p_plus, p_minus = path.position(s(times + h)), path.position(s(np.maximum(times - h, 0.0)))
    dt_minus = times - np.maximum(times - h, 0.0)
    dt_minus[dt_minus == 0] = h
    v_fwd = (p_plus - p) / h
    v_bwd = (p - p_minus) / h
    vel = 0.5 * (v_fwd + v_bwd)
    acc = (v_fwd - v_bwd) / h
    acc[0] = 0.0
    return p, vel, acc


def simulate_near_identity(path, speed, config, sample_period):
    """Forward-simulates the NID tracker from the path's start pose.

    The path is in its own start frame (it starts at the origin heading +x).
    Returns times (N,), poses (N, 3) with theta unwrapped, v (N,) and w (N,)
    sampled every `sample_period` until the carrot reaches the path's end.
    """
    c = config
    s0 = c.lambda0  # start the carrot where the tracked point is
    duration = max((path.length - s0) / speed, sample_period)
    dt = c.time_step
    steps = int(round(duration / dt))
    times = np.arange(steps + 1) * dt
    p_d, pdot_d, pddot_d = _carrot(path, speed, s0, times)

    x = y = th = w = 0.0
    v = speed
    lam, lam_dot = c.lambda0, c.c_lambda * (c.epsilon - c.lambda0)
    record_every = int(round(sample_period / dt))
    out = []
    for k in range(steps + 1):
        if k % record_every == 0:
            out.append((times[k], x, y, th, v, w))
        if k == steps:
            break
        ct, st = math.cos(th), math.sin(th)
        # Tracked point and its velocity: p' = R [v + lambda' ; lambda w].
        px, py = x + lam * ct, y + lam * st
        a1, a2 = v + lam_dot, lam * w
        pdx, pdy = ct * a1 - st * a2, st * a1 + ct * a2
        ux = pddot_d[k, 0] - c.c_d * (pdx - pdot_d[k, 0]) - c.c_p * (px - p_d[k, 0])
        uy = pddot_d[k, 1] - c.c_d * (pdy - pdot_d[k, 1]) - c.c_p * (py - p_d[k, 1])
        # Desired p'' in the body frame, then solve for (v', w').
        bx, by = ct * ux + st * uy, -st * ux + ct * uy
        lam_ddot = -c.c_lambda * lam_dot
        v_dot = bx - lam_ddot + lam * w * w
        w_dot = (by - 2.0 * lam_dot * w - w * v) / lam
        v_dot = min(max(v_dot, -c.a_max), c.a_max)
        w_dot = min(max(w_dot, -c.wdot_max), c.wdot_max)
        v_new = min(max(v + v_dot * dt, -c.v_max), c.v_max)
        w_new = min(max(w + w_dot * dt, -c.w_max), c.w_max)
        # Exact arc with the step's mean velocities.
        vm, wm = 0.5 * (v + v_new), 0.5 * (w + w_new)
        if abs(wm) > 1e-9:
            th_new = th + wm * dt
            x += vm / wm * (math.sin(th_new) - st)
            y -= vm / wm * (math.cos(th_new) - ct)
        else:
            th_new = th
            x += vm * dt * ct
            y += vm * dt * st
        th, v, w = th_new, v_new, w_new
        lam = c.epsilon + (lam - c.epsilon) * math.exp(-c.c_lambda * dt)
        lam_dot = c.c_lambda * (c.epsilon - lam)
    out = np.array(out)
    return out[:, 0], out[:, 1:4], out[:, 4], out[:, 5]
