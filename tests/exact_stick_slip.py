"""An independent, event-driven integration of the one-dimensional stick-slip law, for the
tests: the object over the contact (COM at O, no tilt change), the shaft fixed, the rotor at
constant speed. Between events every mode has a closed-form velocity and position; events
(slip stops, breakaway, lift-off, touch-down) are located by bisection on those closed
forms. Units are the cycle law's similarity units: M = 1 kg, F_0 = 1 N, w = 2 pi rad/s.

    f_v = a cos(2 pi t),   f_N = max(0, 1 - k_n a sin(2 pi t))

Coulomb's law with static friction: at rest the contact sticks while |f_v| <= mu_s f_N;
sliding with sign s, M vdot = f_v - s mu_k f_N; in flight (f_N = 0) nothing acts.
"""

import math

TWO_PI = 2.0 * math.pi


def _bisect(f, lo, hi, tol=1e-13):
    f_lo = f(lo)
    for _ in range(200):
        if hi - lo <= tol:
            break
        mid = 0.5 * (lo + hi)
        f_mid = f(mid)
        if (f_mid > 0) == (f_lo > 0):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return hi


def mean_drift_velocity(a, mu_s, mu_k, k_n=1.0, cycles=60, grid=4000):
    """Mean velocity over the second half of ``cycles`` cycles from rest at t = 0."""
    def f_v(t):
        return a * math.cos(TWO_PI * t)

    def load(t):  # f_N before clipping
        return 1.0 - k_n * a * math.sin(TWO_PI * t)

    def vel_integral(t, s):  # antiderivative of f_v - s mu_k f_N (in contact)
        return (a * math.sin(TWO_PI * t) / TWO_PI
                - s * mu_k * (t + k_n * a * math.cos(TWO_PI * t) / TWO_PI))

    def pos_integral(t, s):  # antiderivative of vel_integral
        return (-a * math.cos(TWO_PI * t) / TWO_PI ** 2
                - s * mu_k * (t * t / 2.0 + k_n * a * math.sin(TWO_PI * t) / TWO_PI ** 2))

    dt = 1.0 / grid
    t_end = float(cycles)
    t, v, x = 0.0, 0.0, 0.0
    mode = "stick"  # stick | slip | flight
    s = 0
    x_half = None
    half = t_end / 2.0

    def advance(t0, v0, x0, mode, s, t1):
        """State at t1 within one mode starting at (t0, v0, x0)."""
        if mode == "slip":
            v1 = v0 + vel_integral(t1, s) - vel_integral(t0, s)
            x1 = (x0 + (v0 - vel_integral(t0, s)) * (t1 - t0)
                  + pos_integral(t1, s) - pos_integral(t0, s))
            return v1, x1
        return v0, x0 + v0 * (t1 - t0)

    while t < t_end:
        # The event function of the current mode: its sign change ends the mode.
        if mode == "stick":
            def event(tt):
                return abs(f_v(tt)) - mu_s * max(0.0, load(tt))
        elif mode == "flight":
            def event(tt):
                return load(tt)
        else:
            def event(tt, t0=t, v0=v, s=s):
                value = v0 + vel_integral(tt, s) - vel_integral(t0, s)
                return min(s * value, load(tt))
        t_next = min(t + dt, t_end)
        start_sign = event(t + 1e-12) > 0
        if (event(t_next) > 0) == start_sign and t_next < t_end:
            if x_half is None and t_next >= half:
                x_half = advance(t, v, x, mode, s, half)[1]
            v, x = advance(t, v, x, mode, s, t_next)
            t = t_next
            continue
        if (event(t_next) > 0) == start_sign:  # reached the end
            v, x = advance(t, v, x, mode, s, t_next)
            t = t_next
            break
        t_event = _bisect(event, t + 1e-12, t_next)
        if x_half is None and t_event >= half:
            x_half = advance(t, v, x, mode, s, half)[1]
        v, x = advance(t, v, x, mode, s, t_event)
        t = t_event
        # The new mode at t.
        if load(t + 1e-12) <= 0.0:
            mode = "flight"
        elif mode == "slip" and s * v <= 0.0 or mode in ("stick", "flight") and v == 0.0:
            v = 0.0
            push = f_v(t + 1e-12)
            if abs(push) > mu_s * load(t + 1e-12):
                mode, s = "slip", (1 if push > 0 else -1)
            else:
                mode = "stick"
        else:
            mode, s = "slip", (1 if v > 0 else -1)
    return (x - x_half) / (t_end - half)
