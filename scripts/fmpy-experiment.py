#!/usr/bin/env python3
"""Cross-check experiment (the orchestrator's scenarios/paper.toml is the real one): the
controller FMU and the arm FMU coupled by a master loop on fmpy's FMU2Slave, written to
a CSV plus a summary.

    cargo fmu
    $(scripts/python-env.sh)/bin/python scripts/fmpy-experiment.py [--step 1e-3]
        [--stop-time 20] [--plant nominal|forearm|arm26] [--out-dir results/fmpy]

--plant nominal (default) sets the arm to its point-mass plant (model = 2) with the
controller's nominal model (inertia = m l^2, gravity_torque = m g l with m = 1.53,
l = 0.21, g = 9.81); --plant forearm keeps the point mass's own defaults (arm26's
forearm: 0.0705 kg.m2, 2.727 N.m), so the controller's model is wrong; --plant arm26 is
the paper's plant, the arm FMU's default (model = 1): arm26's six muscles driven by the
excitations of scenarios/data/paper_excitations.csv.

Writes <out-dir>/coupled.csv (time, theta, theta_dot, theta_d, tau_robot, tau_human,
tau_human_hat at every communication point) and <out-dir>/summary.json, and prints the
summary: tracking error RMS and RMS(tau_h - tau_h_hat)/RMS(tau_h) over t >= 2 s.
"""

import argparse
import json
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "python"))

from fmpy_master import (ARM26, metrics, nominal_arm_parameters,  # noqa: E402
                         point_mass_forearm_parameters, run_coupled)
from fmu_paths import fmu_path  # noqa: E402


def paper_excitations():
    """t -> {excitation.<m>: u} from scenarios/data/paper_excitations.csv, linearly
    interpolated (as the orchestrator's table source does)."""
    import numpy as np

    data = np.genfromtxt(HERE.parent / "scenarios" / "data" / "paper_excitations.csv",
                         delimiter=",", names=True)
    muscles = data.dtype.names[1:]
    return lambda t: {f"excitation.{m}": float(np.interp(t, data["time"], data[m]))
                      for m in muscles}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--step", type=float, default=1e-3, help="communication step (s)")
    p.add_argument("--stop-time", type=float, default=20.0, help="stop time (s)")
    p.add_argument("--plant", choices=["nominal", "forearm", "arm26"], default="nominal")
    p.add_argument("--out-dir", type=pathlib.Path, default=HERE.parent / "results" / "fmpy")
    args = p.parse_args()
    if not (args.step > 0 and args.stop_time > 0):
        p.error("--step and --stop-time must be > 0")

    try:
        controller, arm = fmu_path("controller"), fmu_path("arm")
    except FileNotFoundError as e:
        sys.exit(f"fmpy-experiment: {e}")

    arm_inputs = None
    if args.plant == "nominal":
        arm_parameters = nominal_arm_parameters()
    elif args.plant == "forearm":
        arm_parameters = point_mass_forearm_parameters()
    else:
        arm_parameters = {"model": ARM26}
        arm_inputs = paper_excitations()
    started = time.perf_counter()
    result = run_coupled(controller, arm, step=args.step, stop_time=args.stop_time,
                         arm_parameters=arm_parameters, arm_inputs=arm_inputs)
    wall = time.perf_counter() - started

    args.out_dir.mkdir(parents=True, exist_ok=True)
    csv = args.out_dir / "coupled.csv"
    cols = result.columns()
    with open(csv, "w") as f:
        f.write(",".join(cols) + "\n")
        for row in zip(*cols.values()):
            f.write(",".join(repr(float(x)) for x in row) + "\n")

    summary = {
        "controller_fmu": str(controller),
        "arm_fmu": str(arm),
        "plant": args.plant,
        "arm_parameters": arm_parameters,
        "communication_step_s": args.step,
        "stop_time_s": args.stop_time,
        "samples": len(result.time),
        "wall_time_s": round(wall, 3),
        "metrics_after_s": 2.0,
        **metrics(result, after=2.0),
    }
    (args.out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"wrote {csv} and {args.out_dir / 'summary.json'}")
    print(f"plant {args.plant}, step {args.step} s, {args.stop_time} s simulated in {wall:.2f} s")
    print(f"tracking error RMS (t >= 2 s): {summary['tracking_rms_rad']:.3e} rad")
    print(f"RMS(tau_h - tau_h_hat)/RMS(tau_h) (t >= 2 s): "
          f"{100 * summary['torque_relative_rms']:.3f} %")


if __name__ == "__main__":
    main()
