"""Speed of the coupled model: `python benchmarks/coupled.py` prints one JSON line.

- ``linearize_median_s``: static equilibrium + linearisation of one operating point (13.9 m/s),
  median of repeated runs; its baseline ``evaluation_median_s``, one evaluation of the nonlinear
  model's state derivative and outputs at that operating point (same run), and
  ``linearize_over_evaluation`` their ratio: the linearisation's cost in model evaluations (the
  central differences take 2 x (11 states + 2 inputs + 4 disturbances) of each, the equilibrium's
  Newton iterations the rest);
- ``tune_schedule_median_s``: controller tuning of one design at every Table 6 wind speed, each on
  a linear model with a nominal drag linearisation (the models built beforehand), and
  ``tune_over_linearize`` its ratio to building those ``n_wind_speeds`` linear models in the same run;
- ``machine``: the load the figures were measured under.

Targets (issue 5): linearisation < 50 ms, schedule tuning < 2 s (docs/acceptance.md).
"""

from __future__ import annotations

import json
import sys

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from _common import coarse_model, machine, median_time  # noqa: E402

import numpy as np  # noqa: E402

from model.control import tune_controller  # noqa: E402
from model.coupled import outputs, state_derivative  # noqa: E402
from model.drag import borgman_coefficients  # noqa: E402
from model.frequency_domain import with_linear_damping  # noqa: E402
from model.load_case import controller_region  # noqa: E402
from model.system import linear_model  # noqa: E402

WIND_SPEEDS = (5.0, 7.1, 10.3, 13.9, 17.9, 22.1, 25.0)


def main() -> None:
    dm = coarse_model()
    lin, _ = linear_model(dm, 13.9)  # warm caches (rotor surfaces, mooring table)
    lin_t = median_time(lambda: linear_model(dm, 13.9))
    op = lin.operating
    turbine = dm.turbine
    evaluation = median_time(lambda: (state_derivative(turbine, op.state, op.inputs, op.disturbances),
                                      outputs(turbine, op.state, op.inputs, op.disturbances)), repeat=51)
    jac = dm.nodes.jacobian()
    b = borgman_coefficients(dm.nodes, np.full(dm.nodes.count, 0.1))
    damping = jac.T @ (b[:, None] * jac)
    build = lambda: [linear_model(dm, v) for v in WIND_SPEEDS]
    models = [(with_linear_damping(lin, damping), op) for lin, op in build()]
    rated = dm.rotor.rated_wind_speed()

    def tune_all():
        for lin, op in models:
            tune_controller(lin, op.dtorque_drotor_speed, op.dtorque_dpitch, dm.turbine.drivetrain_inertia, controller_region(op, rated))

    tune_t = median_time(tune_all, repeat=5)
    build_t = median_time(build, repeat=3)
    print(json.dumps({"linearize_median_s": round(lin_t, 4), "evaluation_median_s": round(evaluation, 6),
                      "linearize_over_evaluation": round(lin_t / evaluation, 1),
                      "tune_schedule_median_s": round(tune_t, 4), "linearize_schedule_median_s": round(build_t, 4),
                      "tune_over_linearize": round(tune_t / build_t, 2), "n_wind_speeds": len(WIND_SPEEDS),
                      "machine": machine()}))


if __name__ == "__main__":
    main()
