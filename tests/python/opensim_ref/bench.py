"""Times one 1 ms step of OpenSim 4.6 stepping arm26 (shoulder locked, robot
CoordinateActuator, inputs held per step by a PrescribedController), on the same
scenario as the Rust `bench_step` example: the fidelity tests' excitation profiles and
the PD robot torque on the paper's th_d. Prints the median step time; a step is
set inputs + invalidate cache + Manager.integrate (reading outputs is timed apart)."""

import sys
import time

import numpy as np

from . import arm26_ref as ref


def main(seconds=3.0):
    sim = ref.Arm26()
    dt = 1e-3
    n = int(round(seconds / dt))
    sim.start(0.2, ref.excitations(0.0))
    step_t = np.zeros(n)
    read_t = np.zeros(n)
    kp, kd = 60.0, 6.0
    for k in range(n):
        t = k * dt
        th, thd = sim.state_now()
        d, dd = ref.desired(t)
        tau = kp * (d - th) + kd * (dd - thd)
        u = ref.excitations(t)
        t0 = time.perf_counter()
        sim.step((k + 1) * dt, u, tau)
        t1 = time.perf_counter()
        sim.read()
        t2 = time.perf_counter()
        step_t[k] = t1 - t0
        read_t[k] = t2 - t1
    med = float(np.median(step_t))
    print(f"arm26 opensim 4.6: {n} steps of 1 ms: median {med * 1e6:.1f} us, mean {step_t.mean() * 1e6:.1f} us "
          f"(+ reading outputs: median {np.median(read_t) * 1e6:.1f} us)")
    print(f"arm26 opensim 4.6: final theta {sim.state_now()[0]:.6f} rad")
    print(f"OPENSIM_MEDIAN_US={med * 1e6:.4f}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 3.0)
