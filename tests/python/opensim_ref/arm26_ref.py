"""OpenSim 4.6 reference runs of arm26 with the shoulder locked at 0 and a
CoordinateActuator (optimal force 1) on r_elbow_flex, as issue 5 describes:
a PrescribedController with one Constant per actuator, values set at each step start
followed by invalidateAllCacheAtOrAbove(Stage.Velocity); a Manager with integrator
accuracy 1e-5 (RungeKuttaMerson, OpenSim's default); equilibrateMuscles at the start;
realizeDynamics before reading forces. The human torque is sum(moment arm * tendon
force)."""

import math
import os

import numpy as np

MUSCLES = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]


def _osim():
    import opensim  # noqa: PLC0415  (imported lazily: heavy)

    opensim.Logger.setLevelString("error")
    return opensim


def osim_path():
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, "..", "..", "..", "reference", "arm26.osim"))


class Arm26:
    """arm26 in OpenSim with the shoulder locked, a robot actuator and a
    PrescribedController whose Constant values are the held inputs."""

    def __init__(self, accuracy=1e-5, strength=None):
        """`strength`: a scale of each muscle's maximal isometric force, in MUSCLES
        order (the arm FMU's `strength.<m>`; default arm26's own forces)."""
        osim = _osim()
        self.osim = osim
        m = osim.Model(osim_path())
        if strength is not None:
            if len(strength) != len(MUSCLES):
                raise ValueError(f"strength: {len(strength)} scales for {len(MUSCLES)} muscles")
            for n, k in zip(MUSCLES, strength):
                mu = m.getMuscles().get(n)
                mu.setMaxIsometricForce(float(k) * mu.getMaxIsometricForce())
        sh = m.getCoordinateSet().get("r_shoulder_elev")
        sh.setDefaultValue(0.0)
        sh.setDefaultLocked(True)
        act = osim.CoordinateActuator("r_elbow_flex")
        act.setName("robot")
        act.setOptimalForce(1.0)
        act.setMinControl(-math.inf)
        act.setMaxControl(math.inf)
        m.addForce(act)
        ctrl = osim.PrescribedController()
        ctrl.setName("inputs")
        self.consts = {}
        names = MUSCLES + ["robot"]
        for n in names:
            ctrl.addActuator(m.getActuators().get(n))
        for n in names:
            c = osim.Constant(0.0)
            ctrl.prescribeControlForActuator(n, c)
        m.addController(ctrl)
        self.state = m.initSystem()
        self.model = m
        pc = osim.PrescribedController.safeDownCast(m.getControllerSet().get("inputs"))
        fs = pc.get_ControlFunctions()
        for i, n in enumerate(names):
            self.consts[n] = osim.Constant.safeDownCast(fs.get(i))
        self.elbow = m.getCoordinateSet().get("r_elbow_flex")
        self.muscles = [m.getMuscles().get(n) for n in MUSCLES]
        self.accuracy = accuracy
        self.manager = None

    def geometry(self, thetas):
        """(lengths, moment arms) arrays of shape (len(thetas), 6)."""
        s = self.state
        L = np.zeros((len(thetas), 6))
        R = np.zeros((len(thetas), 6))
        for k, th in enumerate(thetas):
            self.elbow.setValue(s, float(th), False)
            self.model.realizePosition(s)
            for i, mu in enumerate(self.muscles):
                gp = mu.getGeometryPath()
                L[k, i] = gp.getLength(s)
                R[k, i] = gp.computeMomentArm(s, self.elbow)
        return L, R

    def set_inputs(self, excitation, tau_robot):
        for n, u in zip(MUSCLES, excitation):
            self.consts[n].setValue(float(u))
        self.consts["robot"].setValue(float(tau_robot))

    def start(self, theta0, excitation0, theta_dot0=0.0, activation0=None, t0=0.0):
        """At time t0 (default 0), elbow at theta0 moving at theta_dot0 (default at
        rest), activations = activation0 (default excitation0), fibres equilibrated."""
        s = self.state
        self.set_inputs(excitation0, 0.0)
        s.setTime(float(t0))
        self.elbow.setValue(s, float(theta0), False)
        self.elbow.setSpeedValue(s, float(theta_dot0))
        for mu, a in zip(self.muscles, excitation0 if activation0 is None else activation0):
            mu.setActivation(s, float(a))
        self.model.equilibrateMuscles(s)
        self.manager = self.osim.Manager(self.model)
        self.manager.setIntegratorAccuracy(self.accuracy)
        self.manager.setWriteToStorage(False)
        self.manager.setPerformAnalyses(False)
        self.manager.initialize(s)
        self.cur = self.manager.getState()

    def read(self, s=None):
        """theta, theta_dot, tau_human, per-muscle activation, fibre length, tendon
        force, moment arm."""
        s = self.cur if s is None else s
        self.model.realizeDynamics(s)
        a = np.array([mu.getActivation(s) for mu in self.muscles])
        lm = np.array([mu.getFiberLength(s) for mu in self.muscles])
        ft = np.array([mu.getTendonForce(s) for mu in self.muscles])
        r = np.array([mu.getGeometryPath().computeMomentArm(s, self.elbow) for mu in self.muscles])
        th = self.elbow.getValue(s)
        thd = self.elbow.getSpeedValue(s)
        return th, thd, float(np.dot(r, ft)), a, lm, ft, r

    def read_joint(self, s=None):
        """theta, theta_dot, tau_human only: what a co-simulation master exchanges
        (cheaper than read(), which also collects the per-muscle arrays)."""
        s = self.cur if s is None else s
        self.model.realizeDynamics(s)
        tau = 0.0
        for mu in self.muscles:
            tau += mu.getGeometryPath().computeMomentArm(s, self.elbow) * mu.getTendonForce(s)
        return self.elbow.getValue(s), self.elbow.getSpeedValue(s), tau

    def read_fibers(self, s=None):
        """Fibre lengths l_M (m) and velocities l_M' (m/s, lengthening positive) in
        MUSCLES order: what the arm FMU's fiber_length.<m>, fiber_velocity.<m> give a
        patient's muscle spindles."""
        s = self.cur if s is None else s
        self.model.realizeVelocity(s)
        return ([mu.getFiberLength(s) for mu in self.muscles],
                [mu.getFiberVelocity(s) for mu in self.muscles])

    def state_now(self):
        return self.elbow.getValue(self.cur), self.elbow.getSpeedValue(self.cur)

    def step(self, t_next, excitation, tau_robot):
        """Holds the inputs until t_next."""
        self.set_inputs(excitation, tau_robot)
        self.cur.invalidateAllCacheAtOrAbove(self.osim.Stage(self.osim.Stage.Velocity))
        self.cur = self.manager.integrate(float(t_next))
        return self.cur


def desired(t):
    w = t + 1.5 * math.pi
    return 1.57 * math.sin(w) + 1.5, 1.57 * math.cos(w)


def excitations(t):
    """Smooth profiles in 0..1 in the spirit of the paper's Fig. 3: the flexors
    (biceps, brachialis) rise and fall in phase with th_d (which peaks at t = pi), the
    extensors (triceps) in counter-phase; never below Thelen2003Muscle's minimum
    activation 0.01."""
    s = 0.5 - 0.5 * math.cos(t)
    flex = 0.02 + 0.12 * s
    ext = 0.01 + 0.02 * (1.0 - s)
    return [ext, ext, ext, flex, flex, flex]


def run_opensim(t_end=10.0, dt=1e-3, theta0=0.2, pd=None):
    """Runs OpenSim; returns dict of arrays sampled at each communication point."""
    sim = Arm26()
    n = int(round(t_end / dt))
    ts = np.arange(n + 1) * dt
    u0 = excitations(0.0)
    sim.start(theta0, u0)
    rows = []
    for k in range(n):
        t = ts[k]
        u = excitations(t)
        th, thd = sim.state_now()
        if pd is None:
            tau = 0.0
        else:
            kp, kd = pd
            d, dd = desired(t)
            tau = kp * (d - th) + kd * (dd - thd)
        if k == 0:
            rows.append((t, tau) + sim.read())
        sim.step(ts[k + 1], u, tau)
        rows.append((ts[k + 1], tau) + sim.read())
    return _collect(rows)


def _collect(rows):
    return {
        "t": np.array([r[0] for r in rows]),
        "tau_robot": np.array([r[1] for r in rows]),
        "theta": np.array([r[2] for r in rows]),
        "theta_dot": np.array([r[3] for r in rows]),
        "tau_human": np.array([r[4] for r in rows]),
        "a": np.array([r[5] for r in rows]),
        "lm": np.array([r[6] for r in rows]),
        "ft": np.array([r[7] for r in rows]),
        "r": np.array([r[8] for r in rows]),
    }


def write_inputs(path, t_end=10.0, dt=1e-3):
    n = int(round(t_end / dt))
    with open(path, "w") as f:
        f.write("t,tau_robot," + ",".join("u_" + m for m in MUSCLES) + "\n")
        for k in range(n + 1):
            t = k * dt
            f.write(",".join(repr(x) for x in [t, 0.0] + excitations(t)) + "\n")
