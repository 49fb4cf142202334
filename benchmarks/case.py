"""Speed of one load case: `python benchmarks/case.py` prints one JSON line.

case_median_s: one load case (drag fixed point included, with the slow drift re-evaluated from the
closed-loop RAO every iteration as the study does; controller gains and the linear model of the
wind speed already built), median of repeated runs; static_drift_median_s: the same with the
hydrodynamics' fixed drift; loop_ratio: the case with the spectra computed by a per-frequency
Python loop of linear solves, divided by case_median_s (same run); second_order_median_s: the
second-order aerodynamic response of the solved case (square-law spectra and their response;
``model.load_case.solve_wind_speed(..., second_order_aero=True)`` adds it per case),
second_order_ratio = second_order_median_s / case_median_s, and rotor_quadratic_median_s: the
rotor's Hessian and load columns, built once per wind speed. wind_speed_median_s: the three sea
states of the wind speed as the study solves them (``model.load_case.solve_wind_speed``: controller
tuning, drag <-> controller passes, each case refined around its narrow resonances and solved
again), wind_speed_unrefined_median_s the same on the shared grid alone (``refine_grid=False``),
refinement_ratio their ratio, added_frequencies the most points a case added. Memory: case_peak_alloc_mb, the
peak of the memory allocated during one case (tracemalloc, to which numpy reports its arrays),
loop_peak_alloc_mb the same for the per-frequency loop, and peak_alloc_ratio = case / loop (the
batched solves hold every frequency's matrices at once, the loop builds its own array of them:
0.83 measured on 2026-12-24)."""

from __future__ import annotations

import json
import sys

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _common import coarse_model, machine, median_time, peak_alloc_mb  # noqa: E402

import numpy as np  # noqa: E402

from model import frequency_domain as fdm  # noqa: E402
from model.control import tune_controller  # noqa: E402
from model.drag import borgman_coefficients  # noqa: E402
from model.environment import paper_load_cases  # noqa: E402
from model.load_case import sea_and_wind, slow_drift_following_motion, solve_wind_speed  # noqa: E402
from model.system import linear_model  # noqa: E402


def main() -> None:
    dm = coarse_model()
    case = [c for c in paper_load_cases() if c.wind_speed == 13.9][1]
    lin, op = linear_model(dm, 13.9)
    f = fdm.response_frequency_grid()
    env = sea_and_wind(case, dm.hydro, dm.nodes, f, rotor_speed=op.rotor_speed)
    jac = dm.nodes.jacobian()
    b = borgman_coefficients(dm.nodes, np.full(dm.nodes.count, 0.1))
    gains = tune_controller(fdm.with_linear_damping(lin, jac.T @ (b[:, None] * jac)), op.dtorque_drotor_speed,
                            op.dtorque_dpitch, dm.turbine.drivetrain_inertia, "above")
    drift = slow_drift_following_motion(case, dm.hydro, dm.nodes, f)
    run = lambda: fdm.solve_drag_fixed_point(lin, gains, dm.nodes, env, slow_drift=drift)
    sol = run()
    vectorised = median_time(run, repeat=31)  # a few ms each: many repeats steady the median
    static = median_time(lambda: fdm.solve_drag_fixed_point(lin, gains, dm.nodes, env), repeat=31)
    case_peak = peak_alloc_mb(run)

    from dataclasses import replace

    from model.control import closed_loop
    from model.coupled import rotor_quadratic

    env_final = replace(env, drift_psd=drift.force_psd(sol.drift_coefficient))
    cl = closed_loop(fdm.with_linear_damping(lin, sol.platform_damping), gains)
    quadratic = rotor_quadratic(dm.turbine, lin.operating, lin.state_names)  # once per wind speed
    second = median_time(lambda: fdm.second_order_aero_psd(cl, quadratic, env_final, dm.nodes, sol.node_damping), repeat=11)
    hessian = median_time(lambda: rotor_quadratic(dm.turbine, lin.operating, lin.state_names), repeat=11)

    original = fdm._Resolvent

    class LoopResolvent(original):
        """Per-frequency Python loop of dense solves (the baseline)."""

        def __init__(self, a, b, omega):
            self.a, self.b, self.omega, self.modal = a, b, omega, None
            n = a.shape[0]
            self.full = np.array([np.linalg.solve(1j * w * np.eye(n) - a, b) for w in omega])

    cases = [c for c in paper_load_cases() if c.wind_speed == 13.9]
    # interleaved, so that a change of the machine's speed during the run hits both alike
    refined_times, unrefined_times = [], []
    for _ in range(7):
        refined_times.append(median_time(lambda: solve_wind_speed(dm, cases), repeat=1))
        unrefined_times.append(median_time(lambda: solve_wind_speed(dm, cases, refine_grid=False), repeat=1))
    refined, unrefined = float(np.median(refined_times)), float(np.median(unrefined_times))
    added = max(c.added_frequencies for c in solve_wind_speed(dm, cases).cases)

    fdm._Resolvent = LoopResolvent
    try:
        looped = median_time(run, repeat=3)
        loop_peak = peak_alloc_mb(run)
    finally:
        fdm._Resolvent = original
    print(json.dumps({
        "case_median_s": round(vectorised, 5), "static_drift_median_s": round(static, 5), "loop_median_s": round(looped, 5),
        "loop_ratio": round(looped / vectorised, 2), "second_order_median_s": round(second, 5),
        "second_order_ratio": round(second / vectorised, 2), "rotor_quadratic_median_s": round(hessian, 5),
        "case_peak_alloc_mb": round(case_peak, 2), "loop_peak_alloc_mb": round(loop_peak, 2),
        "peak_alloc_ratio": round(case_peak / loop_peak, 2), "drag_iterations": sol.iterations,
        "frequencies": int(f.size), "converged": bool(sol.converged),
        "wind_speed_median_s": round(refined, 4), "wind_speed_unrefined_median_s": round(unrefined, 4),
        "refinement_ratio": round(refined / unrefined, 2), "added_frequencies": int(added), "machine": machine(),
    }))


if __name__ == "__main__":
    main()
