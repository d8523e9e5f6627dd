#!/usr/bin/env python3
"""The notional vehicle's maneuvers of Fig. 14 with SciPy's Radau: the baseline of scripts/bench.sh.

The equations are written here from docs/model.md (the actuator of §2 with the modes of §3, the
submerged 3-DOF body of §7), in plain Python on floats, not translated from the Rust: the mass
matrix is solved by elimination on its structure, the crossflow integrals are taken along the
hull in x, the modes are switched between `solve_ivp` calls at terminal events (the stall cut of
the maneuvers among them). The parameters and the three scenarios are read from
data/notional_vehicle.toml. Every run of the three stays at least 2 m under water, where the free
surface of §8 does not act (checked: the script refuses a run that comes within 1 m of it).

    scipy_vehicle.py SCENARIO --rtol R [--repeat N]   -> one JSON line: final state, time, work

The time is `solve_ivp`'s alone, all segments, the median of N runs; the final state is in the
units of `vbs simulate --json`'s `final`.
"""

import argparse
import json
import math
import pathlib
import statistics
import sys
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp

ROOT = pathlib.Path(__file__).resolve().parents[2]
PARAMS = ROOT / "data" / "notional_vehicle.toml"

# State: X, Z, theta, u, w, q, then per tank (fore, aft): omega, i, Vw.
X, Z, TH, U, W, Q = range(6)


def value(table, key):
    return float(table[key][0])


class Vehicle:
    """The constants of docs/model.md §2 and §7 for the parameter file."""

    def __init__(self, path):
        p = tomllib.loads(path.read_text())
        env, a, hull = p["environment"], p["actuator"], p["hull"]
        self.rho, self.g, self.patm = value(env, "rho"), value(env, "g"), value(env, "p_atm")
        self.vt = value(a, "tank_volume")
        self.at = value(a, "tank_area")
        # Eq. 3: the precharge for the depth limit with the safety factor.
        self.pg0 = value(a, "safety_factor") * (self.patm + self.rho * self.g * value(a, "depth_limit"))
        self.ap = value(a, "tubing_area")
        self.eta = value(a, "nozzle_efficiency")
        self.delta = value(a, "pump_displacement")
        self.mu = value(a, "volumetric_efficiency")
        self.ke = value(a, "motor_torque_constant")
        self.kb = value(a, "motor_speed_constant")
        self.r = value(a, "motor_resistance")
        self.l = value(a, "motor_inductance")
        self.j = value(a, "inertia")
        self.bv = value(a, "viscous_damping")
        self.fill0 = value(a, "initial_fill")
        self.e_nom = value(a, "nominal_voltage")
        self.length, self.width = value(hull, "length"), value(hull, "width")
        self.ca0 = value(hull, "axial_drag_coefficient")
        self.cdn = value(hull, "crossflow_drag_coefficient")
        comps = p["vehicle"]["component"]
        b = sum(c["buoyancy"] for c in comps)
        # Eq. 30: the CB, the origin of the body frame.
        xcb = sum(c["buoyancy"] * c["x"] for c in comps) / b
        zcb = sum(c["buoyancy"] * c["z"] for c in comps) / b
        self.buoyancy = b
        self.m_dry = sum(c["mass"] for c in comps)
        self.mx_dry = sum(c["mass"] * (c["x"] - xcb) for c in comps)
        self.mz_dry = sum(c["mass"] * (c["z"] - zcb) for c in comps)
        self.iy_dry = sum(c["mass"] * ((c["x"] - xcb) ** 2 + (c["z"] - zcb) ** 2) for c in comps)
        tank = {c["tank"]: (c["x"] - xcb, c["z"] - zcb) for c in comps if "tank" in c}
        self.tanks = [tank["fore"], tank["aft"]]
        self.xc = value(hull, "centre_x") - xcb
        # Added mass of the prolate ellipsoid (Fossen, after Lamb).
        aa, bb = self.length / 2, self.width / 2
        e = math.sqrt(1 - (bb / aa) ** 2)
        lg = math.log((1 + e) / (1 - e))
        alpha0 = 2 * (1 - e * e) / e**3 * (lg / 2 - e)
        beta0 = 1 / (e * e) - (1 - e * e) / (2 * e**3) * lg
        mf = 4 / 3 * math.pi * self.rho * aa * bb * bb
        iyf = mf * (aa * aa + bb * bb) / 5
        kp = e**4 * (beta0 - alpha0) / ((2 - e * e) * (2 * e * e - (2 - e * e) * (beta0 - alpha0)))
        self.a11 = alpha0 / (2 - alpha0) * mf
        self.a33 = beta0 / (2 - beta0) * mf
        self.a55 = kp * iyf
        self.half = aa
        # Integrator scales (docs/model.md §11): the absolute tolerance is rtol times these.
        self.scales = [1.0, 1.0, 1.0, 0.1, 0.1, 0.1] + [self.e_nom / self.kb, self.e_nom / self.r, self.vt] * 2

    def static_pitch(self, vw):
        m = self.m_dry + self.rho * (vw[0] + vw[1])
        mx = self.mx_dry + self.rho * sum(v * t[0] for v, t in zip(vw, self.tanks))
        mz = self.mz_dry + self.rho * sum(v * t[1] for v, t in zip(vw, self.tanks))
        return math.atan2(-mx / m, mz / m)


def crossflow(v, w, q):
    """Dz and Dtheta: ½ ρ Cdn ∫ dd(x) w_p |w_p| dx and −½ ρ Cdn ∫ x dd(x) w_p |w_p| dx along the
    hull, dd(x) = d sqrt(1 − ((x − x_c)/a)²), w_p = w − x q, in closed form: with x = x_c + a s,
    w_p = c0 + c1 s, and on each piece where w_p keeps its sign the integrand is a polynomial in
    s times sqrt(1 − s²)."""
    a, xc = v.half, v.xc
    c0, c1 = w - q * xc, -q * a

    def moments(s):
        # ∫ s^k sqrt(1 − s²) ds for k = 0..3, at s.
        r = math.sqrt(max(1 - s * s, 0.0))
        t = math.asin(max(-1.0, min(1.0, s)))
        return (
            (s * r + t) / 2,
            -(r**3) / 3,
            (t - s * r * (1 - 2 * s * s)) / 8,
            r**5 / 5 - r**3 / 3,
        )

    edges = [-1.0, 1.0]
    if c1 != 0.0 and -1.0 < -c0 / c1 < 1.0:
        edges = [-1.0, -c0 / c1, 1.0]
    i0 = i1 = 0.0
    for lo, hi in zip(edges, edges[1:]):
        sign = 1.0 if c0 + c1 * (lo + hi) / 2 >= 0 else -1.0
        mh, ml = moments(hi), moments(lo)
        d = [x - y for x, y in zip(mh, ml)]
        # (c0 + c1 s)² = c0² + 2 c0 c1 s + c1² s².
        i0 += sign * (c0 * c0 * d[0] + 2 * c0 * c1 * d[1] + c1 * c1 * d[2])
        i1 += sign * (c0 * c0 * d[1] + 2 * c0 * c1 * d[2] + c1 * c1 * d[3])
    k = 0.5 * v.rho * v.cdn * v.width * a
    # x = x_c + a s: ∫ x (...) dx = a (x_c I0 + a I1).
    return k * i0, -k * (xc * i0 + a * i1)


class Run:
    """One maneuver: inputs, modes and the hybrid loop of solve_ivp segments."""

    def __init__(self, v, scenario):
        self.v = v
        self.voltage = [0.0, 0.0]
        self.kappa = [0.0, 0.0]
        self.cut = [False, False]
        for k, side in enumerate(["fore", "aft"]):
            s = scenario.get(side, {})
            self.voltage[k] = float(s.get("voltage", 0.0))
            self.kappa[k] = float(s.get("vent_ratio", 0.0))
            self.cut[k] = bool(s.get("cut_at_stall", False))
        self.depth0 = float(scenario["initial_depth"])
        self.duration = float(scenario["duration"])
        # Modes: rotor free, armed (above 10 % of E/Kb), bladder empty.
        self.free = [False, False]
        self.armed = [False, False]
        self.empty = [False, False]
        self.shallowest = math.inf

    def pressures(self, k, vw, depth):
        v = self.v
        pg = v.pg0 * v.vt / (v.vt - vw) if vw < v.vt else math.inf
        pz = v.patm + v.rho * v.g * max(depth, 0.0)
        return pg, pz

    def tank_depth(self, k, z, th):
        x, zk = self.v.tanks[k]
        return z - x * math.sin(th) + zk * math.cos(th)

    def vent(self, k, pg, pz):
        v, kap = self.v, self.kappa[k]
        if kap <= 0:
            return 0.0
        dp = pg - pz
        return math.copysign(kap * v.at * math.sqrt(2 * v.eta * abs(dp) / (v.rho * (1 - kap * kap))), dp)

    def rhs(self, t, y):
        v = self.v
        x_, z, th, u, w, q = y[:6]
        s, c = math.sin(th), math.cos(th)
        out = [0.0] * 12
        vw = [y[8], y[11]]
        for k in range(2):
            om, cur = y[6 + 3 * k], y[7 + 3 * k]
            pg, pz = self.pressures(k, vw[k], self.tank_depth(k, z, th))
            qp = v.delta * v.mu * om / (2 * math.pi)
            tau = v.delta * (pg - v.rho / 2 * (qp / v.ap) ** 2 - pz) / (2 * math.pi)
            out[6 + 3 * k] = (v.ke * cur - v.bv * om - tau) / v.j if self.free[k] else 0.0
            out[7 + 3 * k] = (self.voltage[k] - v.r * cur - v.kb * om) / v.l
            out[8 + 3 * k] = 0.0 if self.empty[k] else qp - self.vent(k, pg, pz)
        # The body (eq. 32): M nu' = -(C nu + D + G).
        rho = v.rho
        m = v.m_dry + rho * (vw[0] + vw[1])
        mx = v.mx_dry + rho * (vw[0] * v.tanks[0][0] + vw[1] * v.tanks[1][0])
        mz = v.mz_dry + rho * (vw[0] * v.tanks[0][1] + vw[1] * v.tanks[1][1])
        iy = v.iy_dry + rho * sum(vw[k] * (v.tanks[k][0] ** 2 + v.tanks[k][1] ** 2) for k in range(2))
        a11, a33, a55 = v.a11, v.a33, v.a55
        cor = (
            m * w * q - mx * q * q + a33 * w * q,
            -m * u * q - mz * q * q - a11 * u * q,
            mz * w * q + mx * u * q + (a11 - a33) * u * w,
        )
        fa = 0.5 * rho * math.pi * v.width**2 / 4 * v.ca0 * u * abs(u)
        dz, dth = crossflow(v, w, q)
        wt = m * v.g
        g = ((wt - v.buoyancy) * s, -(wt - v.buoyancy) * c, v.g * (mz * s + mx * c))
        r1 = -(cor[0] + fa + g[0])
        r2 = -(cor[1] + dz + g[1])
        r3 = -(cor[2] + dth + g[2])
        # M = [[m + a11, 0, mz], [0, m + a33, -mx], [mz, -mx, Iy + a55]]: eliminate u' and w'.
        p11, p22, p13, p23, p33 = m + a11, m + a33, mz, -mx, iy + a55
        qd = (r3 - p13 * r1 / p11 - p23 * r2 / p22) / (p33 - p13 * p13 / p11 - p23 * p23 / p22)
        out[U] = (r1 - p13 * qd) / p11
        out[W] = (r2 - p23 * qd) / p22
        out[Q] = qd
        out[X] = u * c + w * s
        out[Z] = -u * s + w * c
        out[TH] = q
        return out

    def events(self):
        """The event functions of the modes in force, each (function, handler); a function fires
        falling through zero (docs/model.md §3)."""
        v = self.v
        evs = []
        for k in range(2):
            w_scale, i_scale = v.e_nom / v.kb, v.e_nom / v.r
            o, i_, vi = 6 + 3 * k, 7 + 3 * k, 8 + 3 * k

            def load(y, k=k):
                pg, pz = self.pressures(k, y[8 + 3 * k], self.tank_depth(k, y[Z], y[TH]))
                return v.delta * (pg - pz) / (2 * math.pi)

            if self.free[k]:
                evs.append((lambda t, y, o=o: y[o] / w_scale, ("stop", k)))
            else:
                evs.append((lambda t, y, i_=i_, load=load: (load(y) - v.ke * y[i_]) / (v.ke * i_scale), ("start", k)))
            if self.voltage[k] > 0:
                nl = self.voltage[k] / v.kb
                if self.armed[k]:
                    evs.append((lambda t, y, o=o, nl=nl: (y[o] - 0.01 * nl) / nl, ("stall", k)))
                else:
                    evs.append((lambda t, y, o=o, nl=nl: (0.1 * nl - y[o]) / nl, ("arm", k)))
            if not self.empty[k]:
                evs.append((lambda t, y, vi=vi: y[vi] / v.vt, ("empty", k)))
        return evs

    def handle(self, what, y):
        kind, k = what
        v = self.v
        o, i_ = 6 + 3 * k, 7 + 3 * k
        pg, pz = self.pressures(k, y[8 + 3 * k], self.tank_depth(k, y[Z], y[TH]))
        load = v.delta * (pg - pz) / (2 * math.pi)
        if kind == "start":
            self.free[k] = True
        elif kind == "stop":
            y[o] = 0.0
            if v.ke * y[i_] - load < 0:
                self.free[k] = False
        elif kind == "arm":
            self.armed[k] = True
        elif kind == "stall":
            self.armed[k] = False
            if self.cut[k]:
                self.voltage[k] = 0.0
        elif kind == "empty":
            y[8 + 3 * k] = 0.0
            pg, pz = self.pressures(k, 0.0, self.tank_depth(k, y[Z], y[TH]))
            qp = v.delta * v.mu * y[o] / (2 * math.pi)
            if qp - self.vent(k, pg, pz) < 0:
                self.empty[k] = True
        return y

    def solve(self, rtol):
        v = self.v
        vw0 = [self.v.fill0 * v.vt] * 2
        y = [0.0, self.depth0, v.static_pitch(vw0), 0.0, 0.0, 0.0, 0.0, 0.0, vw0[0], 0.0, 0.0, vw0[1]]
        atol = [rtol * s for s in v.scales]
        t, work = 0.0, {"segments": 0, "steps": 0, "rhs_evaluations": 0, "jacobians": 0, "lu": 0}
        fun = lambda t, yy: self.rhs(t, yy.tolist())
        while t < self.duration:
            evs = self.events()
            funcs = []
            for f, _ in evs:
                f.terminal, f.direction = True, -1
                funcs.append(f)
            sol = solve_ivp(fun, (t, self.duration), y, method="Radau", rtol=rtol, atol=atol, events=funcs)
            if sol.status < 0:
                raise RuntimeError(sol.message)
            work["segments"] += 1
            work["steps"] += len(sol.t) - 1
            work["rhs_evaluations"] += sol.nfev
            work["jacobians"] += sol.njev
            work["lu"] += sol.nlu
            self.shallowest = min(self.shallowest, float(sol.y[Z].min()))
            if sol.status == 1:
                hits = [(te[0], k) for k, te in enumerate(sol.t_events) if len(te)]
                t, k = min(hits)
                y = self.handle(evs[k][1], list(sol.y_events[k][0]))
            else:
                t, y = self.duration, list(sol.y[:, -1])
        return y, work


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario", choices=["pitch", "pitch_depth", "depth"])
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    v = Vehicle(PARAMS)
    scenario = tomllib.loads(PARAMS.read_text())["scenario"][args.scenario]
    times = []
    for _ in range(max(args.repeat, 1)):
        run = Run(v, scenario)
        t0 = time.perf_counter()
        y, work = run.solve(args.rtol)
        times.append(time.perf_counter() - t0)
    if run.shallowest < 1.0:
        sys.exit(f"{args.scenario}: the vehicle came within {run.shallowest:.2f} m of the surface, where these equations no longer hold")
    theta = y[TH]
    final = {
        "depth_m": y[Z],
        "pitch_deg": math.degrees(theta),
        "fill_fore": y[8] / v.vt,
        "fill_aft": y[11] / v.vt,
        "heave_velocity_m_s": -y[U] * math.sin(theta) + y[W] * math.cos(theta),
        "x_m": y[X],
        "u_m_s": y[U],
        "w_m_s": y[W],
        "q_rad_s": y[Q],
    }
    print(json.dumps({"scenario": args.scenario, "rtol": args.rtol, "final": final,
                      "wall_time_s": statistics.median(times), "times_s": times, **work}))


if __name__ == "__main__":
    main()
