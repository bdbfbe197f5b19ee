"""A co-simulation master for the controller and arm FMUs written on fmpy's FMU2Slave:
the loop the issue asks to cross-check our FMUs with (and, until the orchestrator lands,
the stand-in experiment of scripts/fmpy-experiment.py).

At each communication point t (step h, t = k h):
  1. read the arm's outputs theta(t), theta_dot(t), tau_human(t);
  2. set them as the controller's inputs and read tau_robot(t) (direct feedthrough),
     tau_human_hat(t), theta_d(t);
  3. set tau_robot(t) as the arm's input;
  4. step both FMUs from t to t + h.
"""

import shutil
from dataclasses import dataclass

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


class Slave:
    """One FMU instance, addressed by variable names."""

    def __init__(self, path, instance_name):
        # Schema validation is test_fmpy_validate's job; the master only needs the
        # variables, so one failure is reported once, where it belongs.
        self.md = read_model_description(str(path), validate=False)
        self.unzip_dir = extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.fmu.instantiate()

    def refs(self, names):
        return [self.vr[n] for n in names]

    def initialize(self, start_time, stop_time, parameters):
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.fmu.enterInitializationMode()
        for name, value in parameters.items():
            if self.types[name] == "Boolean":
                self.fmu.setBoolean([self.vr[name]], [bool(value)])
            elif self.types[name] == "Integer":
                self.fmu.setInteger([self.vr[name]], [int(value)])
            else:
                self.fmu.setReal([self.vr[name]], [float(value)])
        self.fmu.exitInitializationMode()

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.unzip_dir, ignore_errors=True)


# Values of the arm FMU's structural parameter `model`.
ARM26, POINT_MASS = 1, 2


def nominal_arm_parameters(m=1.53, l=0.21, g=9.81):
    """Arm parameters equal to the controller's nominal model: the point-mass plant
    (model = 2) with I = m l^2, G = m g l."""
    return {"model": POINT_MASS, "inertia": m * l * l, "gravity_torque": m * g * l}


def point_mass_forearm_parameters():
    """The point-mass plant with its own defaults (arm26's forearm inertia and gravity
    torque, not the controller's m l^2 and m g l)."""
    return {"model": POINT_MASS}


@dataclass
class Result:
    """Samples at every communication point."""

    time: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    theta_d: np.ndarray
    tau_robot: np.ndarray
    tau_human: np.ndarray
    tau_human_hat: np.ndarray

    def columns(self):
        return {
            "time": self.time,
            "theta": self.theta,
            "theta_dot": self.theta_dot,
            "theta_d": self.theta_d,
            "tau_robot": self.tau_robot,
            "tau_human": self.tau_human,
            "tau_human_hat": self.tau_human_hat,
        }


def run_coupled(controller_fmu, arm_fmu, step=1e-3, stop_time=20.0,
                arm_parameters=None, controller_parameters=None, arm_inputs=None,
                arm_outputs=()):
    """Runs the closed loop and returns a Result sampled at t = 0, h, ..., stop_time.

    arm_inputs: optional function t -> {arm input name: value}, set at each
    communication point before the step (and before initialization is left, with t = 0,
    so the start state sees them), e.g. the muscle excitations of the arm26 plant.
    arm_outputs: extra arm output names recorded at every point, in Result.extra.
    """
    n = int(round(stop_time / step))
    ctrl = Slave(controller_fmu, "controller")
    arm = Slave(arm_fmu, "arm")
    try:
        ctrl.initialize(0.0, stop_time, controller_parameters or {})
        arm.initialize(0.0, stop_time, {**(arm_parameters or {}),
                                        **(arm_inputs(0.0) if arm_inputs else {})})
        arm_out = arm.refs(["theta", "theta_dot", "tau_human"])
        extra_refs = arm.refs(list(arm_outputs))
        extra = np.empty((n + 1, len(extra_refs)))
        ctrl_in = ctrl.refs(["theta", "theta_dot"])
        ctrl_out = ctrl.refs(["tau_robot", "tau_human_hat", "theta_d"])
        arm_in = arm.refs(["tau_robot"])
        data = np.empty((n + 1, 7))
        for k in range(n + 1):
            t = k * step
            theta, theta_dot, tau_h = arm.fmu.getReal(arm_out)
            ctrl.fmu.setReal(ctrl_in, [theta, theta_dot])
            tau_r, tau_h_hat, theta_d = ctrl.fmu.getReal(ctrl_out)
            arm.fmu.setReal(arm_in, [tau_r])
            if arm_inputs:
                u = arm_inputs(t)
                arm.fmu.setReal(arm.refs(list(u)), list(u.values()))
            if extra_refs:
                extra[k] = arm.fmu.getReal(extra_refs)
            data[k] = (t, theta, theta_dot, theta_d, tau_r, tau_h, tau_h_hat)
            if k < n:
                ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                arm.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
    finally:
        ctrl.close()
        arm.close()
    result = Result(*data.T)
    result.extra = {name: extra[:, j] for j, name in enumerate(arm_outputs)}
    return result


def metrics(result, after=2.0):
    """Tracking error RMS (rad) and the torque estimate's normalised RMS error
    RMS(tau_h - tau_h_hat) / RMS(tau_h), over t >= after."""
    late = result.time >= after
    tracking = np.sqrt(np.mean((result.theta_d[late] - result.theta[late]) ** 2))
    tau_h = result.tau_human[late]
    torque = np.sqrt(np.sum((tau_h - result.tau_human_hat[late]) ** 2) / np.sum(tau_h ** 2))
    return {"tracking_rms_rad": float(tracking), "torque_relative_rms": float(torque)}
