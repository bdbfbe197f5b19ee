//! The arm's FMI 2.0 model: its variable table (one source of truth for the FMU's
//! interface and `modelDescription.xml`) and the hooks of [`fmi2_slave::Model`]. The
//! `fmu-arm` cdylib exports it with `fmi2_slave::export_fmu!`.
//!
//! The structural parameter `model` chooses the plant:
//! - [`MODEL_ARM26`] (1, the default, the paper's plant): OpenSim's arm26 forearm moved
//!   by six Thelen 2003 muscles driven by the inputs `excitation.<m>`, and by
//!   `tau_robot` ([`crate::muscle_plant`], physics in the `arm26` crate);
//! - [`MODEL_POINT_MASS`] (2): the point-mass elbow of eq. 23 driven by a parametric
//!   human torque ([`crate::point_mass`]), kept for the theory tests (the controller's
//!   nominal model). Only this plant reads `inertia`, `gravity_torque` and `human_*`.
//!
//! Outputs are the values at the current communication point. `theta`, `theta_dot`,
//! `tau_human` and the muscle states depend on the plant's state only, never directly on
//! `tau_robot`, so a master can read them first and feed the controller. (Their declared
//! dependencies on the excitations are those of initialization: the start state's
//! fibres are in equilibrium with the start excitations.)

use std::sync::Arc;

use crate::human_torque::{HumanTorqueProfile, SineTerm};
use crate::muscle_plant::{self, MusclePlant, MUSCLES, SAVED_LEN};
use crate::point_mass::{PointMassArm, PointMassParams};
use crate::sensor::{Sensor, SensorParams};
use crate::subject::Subject;
use arm26::{Arm26Model, Inputs, Outputs, N_MUSCLES};
use fmi2_slave::{
    Context, DefaultExperiment, Field, Mode, Model, ModelError, ModelInfo, StateError, StateReader,
    StateWriter,
};

/// `model` value of the arm26 muscle plant (the default).
pub const MODEL_ARM26: i32 = 1;
/// `model` value of the point-mass plant of eq. 23.
pub const MODEL_POINT_MASS: i32 = 2;

/// Start value of every `excitation.<m>` input: a light, constant co-contraction (5 % of
/// full excitation in each muscle) that holds the elbow near its start angle as a relaxed
/// arm would, until a master drives the excitations.
pub const DEFAULT_EXCITATION: [f64; N_MUSCLES] = [0.05; N_MUSCLES];

/// The model's equations, for the FMU's `documentation/index.html`.
pub const EQUATIONS_HTML: &str = r#"<p>The plant is chosen by the structural parameter <code>model</code>:
<code>1</code> (default) the arm26 muscle plant, <code>2</code> the point-mass elbow.</p>
<h3>model = 1: arm26 muscle plant (the paper's plant)</h3>
<p>OpenSim's <code>arm26</code> model (its <code>.osim</code> file, embedded at build time, parsed once per instance) with the shoulder held at 0: the forearm turns
about the elbow coordinate <code>r_elbow_flex</code> = theta, moved by the robot torque (a coordinate actuator with
optimal force 1, positive flexes) and by six Thelen 2003 muscles TRIlong, TRIlat, TRImed, BIClong, BICshort, BRA.</p>
<pre>I_a theta'' = tau_robot + tau_human + tau_gravity(theta)
tau_human   = sum_m r_m(theta) F_T,m          (net muscle moment about the elbow)
a_m'        = (u_m - a_m) / tau(a_m, u_m)      (first-order activation, the file's time constants)
l_M,m'      = Thelen 2003 fibre velocity from F_T(l_MT,m(theta) - l_M,m cos(phi)) = F_iso (a f_L f_V + f_PE) cos(phi)
theta(t0) = theta_start, theta'(t0) = theta_dot_start, a_m(t0) = max(u_m(t0), a_min,m),
l_M,m(t0): fibre in equilibrium with its tendon (OpenSim's equilibrateMuscles)</pre>
<p>u_m are the inputs <code>excitation.&lt;m&gt;</code> (in [0, 1]; values outside are refused with fmi2Error), r_m the
moment arms of the muscle paths (via points, conditional points and wrap cylinders as OpenSim computes them),
l_MT the musculotendon lengths, I_a the forearm's inertia about the elbow axis. The muscle equilibrium is solved at
fmi2ExitInitializationMode from theta_start, theta_dot_start and the start excitations.</p>
<p>Integration over a communication step [t, t + h]: the inputs are held; a linearly implicit Rosenbrock W-method
(second order, third-order error estimate, step-size control; the fibre dynamics are stiff) whose last step lands
exactly on t + h. Its Jacobian (analytic muscle partials) comes with the evaluation at the start of every
integrator step; the first one of a communication step reuses the previous step's last evaluation when the state
is unchanged (the same bits as recomputing it), so an FMU state (also serialized) continues exactly like the original. An integrator failure gives fmi2Discard with a message (the state is left at
t).</p>
<p>The elbow is <b>not clamped</b> (OpenSim does not clamp <code>r_elbow_flex</code> either): theta may leave its nominal
range 0..2.269 rad. A warning (category logStatusWarning, when the master enables it) is logged once each time theta
leaves that range.</p>
<p>Outputs per muscle: <code>activation.&lt;m&gt;</code>, <code>fiber_length.&lt;m&gt;</code> (l_M),
<code>tendon_force.&lt;m&gt;</code> (F_T), <code>moment_arm.&lt;m&gt;</code> (r, positive for a flexor).
<code>inertia</code>, <code>gravity_torque</code> and <code>human_*</code> are not used.</p>
<p>For a patient FMU's muscle spindles, <code>fiber_velocity.&lt;m&gt;</code> is l_M,m' (lengthening positive). Patient
parameters, so that populations of subjects can be drawn: <code>strength.&lt;m&gt;</code> scales muscle m's maximal
isometric force F_iso (atrophy; default 1), and <code>hand_load_mass</code> (kg, default 0) is a point mass at the
forearm's end (the location of arm26's marker <code>r_radius_styloid</code> in the forearm body), added to the
forearm's mass, centre of mass and inertia about the elbow axis. With the defaults the model is arm26's unchanged.</p>
<h3>Sensor: what the controller reads (both plants)</h3>
<pre>q = 2 pi / encoder_counts,   theta_measured = q round(theta / q) + angle_noise xi_k,   xi_k ~ N(0, 1)
v_k = (theta_measured,k - theta_measured,k-1) / h_k,   theta_dot_measured,k = w_k-1 + h_k / (T + h_k) (v_k - w_k-1)</pre>
<p>An incremental encoder of <code>encoder_counts</code> per revolution (0, the default: no quantisation) read at every
communication point, the nearest count being reported, plus optional white noise of <code>angle_noise</code> rad RMS
(default 0) from SplitMix64 seeded by <code>seed</code> (a seed repeats the run bit for bit). Without a tachometer the
velocity is a difference of two readings, low-pass filtered by the backward-Euler step of T w' = v - w,
T = <code>velocity_filter</code> (s, default 0.005: the least torque-estimate error with a 4096-count encoder at 1 ms in scenarios/robust.toml; 0 takes the raw difference). With the ideal sensor (both defaults 0)
<code>theta_measured</code> and <code>theta_dot_measured</code> are the true <code>theta</code> and
<code>theta_dot</code> exactly. At the start the filter holds the true start velocity. Connect the measured outputs to
a controller to put the sensor in the loop; the true ones stay available for evaluation.</p>
<h3>model = 2: point-mass elbow (eq. 23 of Ibarra, Moussa, Lauber, ACC 2024)</h3>
<pre>inertia theta'' = tau_robot + tau_human(t) - gravity_torque sin(theta)
theta(t0) = theta_start,   theta'(t0) = theta_dot_start
tau_human(t) = human_amplitude[1] sin(human_omega[1] t + human_phase[1])
             + human_amplitude[2] sin(human_omega[2] t + human_phase[2])</pre>
<p>Integration over a communication step [t, t + h]: classical Runge-Kutta 4 with ceil(h / 1 ms) equal substeps
landing exactly on t + h; tau_robot is held over the step, tau_human is evaluated at every stage time. The
excitations are not used and the per-muscle outputs are 0.</p>
<p>For both plants, the outputs theta, theta_dot and tau_human at a communication point depend on the state (and
time) only: no direct feedthrough from tau_robot.</p>
<p>Largest communication step: 10 s. A longer <code>fmi2DoStep</code> is refused with fmi2Error and a message naming
this maximum (take several smaller steps).</p>
<p>FMU states: <code>fmi2DeSerializeFMUstate</code> checks, besides format, GUID and checksum (which only detects accidents),
that every restored value is finite and within its physical range: every Real variable, the instance times, the plant state (|theta| &lt;= 1e3 rad, |theta_dot| &lt;= 1e4 rad/s, activations in [0, 1], fibre lengths in (0, 1] m, a positive integrator step, integer counters) and the plant parameters (checked as at fmi2ExitInitializationMode). A value outside is refused with fmi2Error naming the field.</p>
<p>No NaN or infinity leaves the FMU: <code>fmi2GetReal</code> of a value that is not finite (a model that diverged) answers
fmi2Error naming the variable, and a restored state whose outputs are not finite is refused.</p>
"#;

fmi2_slave::variables! {
    /// Variables of the arm FMU.
    pub struct ArmVars {
        tau_robot: f64 {
            vr: 0, name: "tau_robot", causality: Input, variability: Continuous,
            start: 0.0, unit: "N.m",
            description: "Robot (exoskeleton) torque at the elbow, positive flexes, held over each step",
        },
        excitation: [f64; N_MUSCLES] {
            vr: 1, name: "excitation", keys: &MUSCLES, causality: Input, variability: Continuous,
            start: DEFAULT_EXCITATION,
            description: "Neural excitation u of {key} in [0, 1], held over each step (arm26 only)",
        },

        theta: f64 {
            vr: 10, name: "theta", causality: Output, variability: Continuous,
            unit: "rad",
            description: "Elbow angle (r_elbow_flex; not clamped to its nominal range 0..2.269 rad)",
            depends_on: [theta_start],
        },
        theta_dot: f64 {
            vr: 11, name: "theta_dot", causality: Output, variability: Continuous,
            unit: "rad/s",
            description: "Elbow angular velocity",
            depends_on: [theta_dot_start],
        },
        tau_human: f64 {
            vr: 12, name: "tau_human", causality: Output, variability: Continuous,
            unit: "N.m",
            description: "Torque the human applies at the elbow (arm26: the net muscle moment sum r F_T)",
            depends_on: [model, theta_start, theta_dot_start, excitation,
                         human_amplitude, human_omega, human_phase],
        },
        inertia: f64 {
            vr: 20, name: "inertia", causality: Parameter, variability: Fixed,
            start: 0.0705, unit: "kg.m2",
            description: "Point mass only (model = 2): forearm inertia about the elbow I (default: arm26's forearm)",
        },
        gravity_torque: f64 {
            vr: 21, name: "gravity_torque", causality: Parameter, variability: Fixed,
            start: 2.727, unit: "N.m",
            description: "Point mass only (model = 2): peak gravity torque G of I theta'' = tau_robot + tau_human - G sin(theta) (default: arm26's forearm)",
        },
        theta_start: f64 {
            vr: 22, name: "theta_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "rad",
            description: "Elbow angle at the start time",
        },
        theta_dot_start: f64 {
            vr: 23, name: "theta_dot_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "rad/s",
            description: "Elbow angular velocity at the start time",
        },
        model: i32 {
            vr: 24, name: "model", causality: Parameter, variability: Fixed,
            start: MODEL_ARM26,
            description: "Plant: 1 = arm26 muscle plant (the paper's, default), 2 = point-mass elbow of eq. 23 (theory tests)",
        },
        human_amplitude: [f64; 2] {
            vr: 30, name: "human_amplitude", causality: Parameter, variability: Fixed,
            start: [1.2, 0.6], unit: "N.m",
            description: "Point mass only (model = 2): amplitudes a_k of tau_human = a_1 sin(w_1 t + p_1) + a_2 sin(w_2 t + p_2)",
        },
        human_omega: [f64; 2] {
            vr: 32, name: "human_omega", causality: Parameter, variability: Fixed,
            start: [0.9, 2.3], unit: "1/s",
            description: "Point mass only (model = 2): angular frequencies w_k of the human torque terms (rad/s)",
        },
        human_phase: [f64; 2] {
            vr: 34, name: "human_phase", causality: Parameter, variability: Fixed,
            start: [0.4, 0.0], unit: "rad",
            description: "Point mass only (model = 2): phases p_k of the human torque terms",
        },
        activation: [f64; N_MUSCLES] {
            vr: 40, name: "activation", keys: &MUSCLES, causality: Output, variability: Continuous,
            description: "Activation a of {key} (state of its first-order activation dynamics; arm26 only, 0 for the point mass)",
            depends_on: [model, excitation[i]],
        },
        fiber_length: [f64; N_MUSCLES] {
            vr: 50, name: "fiber_length", keys: &MUSCLES, causality: Output, variability: Continuous,
            unit: "m",
            description: "Fibre length l_M of {key} (arm26 only, 0 for the point mass)",
            depends_on: [model, theta_start, theta_dot_start, excitation[i]],
        },
        tendon_force: [f64; N_MUSCLES] {
            vr: 60, name: "tendon_force", keys: &MUSCLES, causality: Output, variability: Continuous,
            unit: "N",
            description: "Tendon force F_T of {key} (arm26 only, 0 for the point mass)",
            depends_on: [model, theta_start, theta_dot_start, excitation[i]],
        },
        moment_arm: [f64; N_MUSCLES] {
            vr: 70, name: "moment_arm", keys: &MUSCLES, causality: Output, variability: Continuous,
            unit: "m",
            description: "Moment arm r of {key} about r_elbow_flex, positive for a flexor (arm26 only, 0 for the point mass)",
            depends_on: [model, theta_start],
        },
        fiber_velocity: [f64; N_MUSCLES] {
            vr: 80, name: "fiber_velocity", keys: &MUSCLES, causality: Output, variability: Continuous,
            unit: "m/s",
            description: "Fibre velocity l_M' of {key}, lengthening positive (what the spindles sense; arm26 only, 0 for the point mass)",
            depends_on: [model, theta_start, theta_dot_start, excitation[i]],
        },
        strength: [f64; N_MUSCLES] {
            vr: 90, name: "strength", keys: &MUSCLES, causality: Parameter, variability: Fixed,
            start: [1.0; N_MUSCLES],
            description: "Scale of the maximal isometric force of {key} (atrophy; 1: arm26's; arm26 only)",
        },
        hand_load_mass: f64 {
            vr: 100, name: "hand_load_mass", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "kg",
            description: "Point mass held in the hand, at the forearm's end (arm26's marker r_radius_styloid; arm26 only)",
        },

        theta_measured: f64 {
            vr: 110, name: "theta_measured", causality: Output, variability: Continuous,
            unit: "rad",
            description: "Elbow angle as the encoder reads it: theta quantised to encoder_counts per revolution, plus angle_noise (the true theta with the defaults)",
            depends_on: [theta_start, encoder_counts, angle_noise, seed],
        },
        theta_dot_measured: f64 {
            vr: 111, name: "theta_dot_measured", causality: Output, variability: Continuous,
            unit: "rad/s",
            description: "Elbow velocity without a tachometer: the difference of two readings of theta_measured, low-pass filtered with time constant velocity_filter (the true theta_dot with the defaults)",
            depends_on: [theta_dot_start],
        },
        encoder_counts: i32 {
            vr: 112, name: "encoder_counts", causality: Parameter, variability: Fixed,
            start: 0,
            description: "Encoder resolution, counts per revolution (0: an ideal angle, no quantisation)",
        },
        angle_noise: f64 {
            vr: 113, name: "angle_noise", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "rad",
            description: "Standard deviation of the white noise added to each angle reading (0: none)",
        },
        velocity_filter: f64 {
            vr: 114, name: "velocity_filter", causality: Parameter, variability: Fixed,
            start: 0.005, unit: "s",
            description: "Time constant of the first-order filter of the measured velocity (0: the raw difference of two readings; unused by the ideal sensor)",
        },
        seed: i32 {
            vr: 115, name: "seed", causality: Parameter, variability: Fixed,
            start: 1,
            description: "Seed of the sensor noise generator (SplitMix64): the same seed gives the same run bit for bit",
        },

    }
}

impl ArmVars {
    /// The point-mass parameters these variables hold.
    pub fn point_mass_params(&self) -> PointMassParams {
        let term = |k: usize| SineTerm {
            amplitude: self.human_amplitude[k],
            omega: self.human_omega[k],
            phase: self.human_phase[k],
        };
        PointMassParams {
            inertia: self.inertia,
            gravity_torque: self.gravity_torque,
            theta_start: self.theta_start,
            theta_dot_start: self.theta_dot_start,
            human: HumanTorqueProfile {
                terms: [term(0), term(1)],
            },
        }
    }

    /// The arm26 inputs held over a step.
    pub fn arm26_inputs(&self) -> Inputs {
        Inputs {
            tau_robot: self.tau_robot,
            excitation: self.excitation,
        }
    }

    /// The sensor these variables describe.
    pub fn sensor_params(&self) -> SensorParams {
        SensorParams {
            encoder_counts: self.encoder_counts,
            angle_noise: self.angle_noise,
            velocity_filter: self.velocity_filter,
            seed: self.seed,
        }
    }

    fn set_reading(&mut self, [angle, velocity]: [f64; 2]) {
        self.theta_measured = angle;
        self.theta_dot_measured = velocity;
    }

    /// The subject these variables describe (`strength.<m>`, `hand_load_mass`).
    pub fn subject(&self) -> Subject {
        Subject {
            strength: self.strength,
            hand_load_mass: self.hand_load_mass,
        }
    }

    /// Writes the arm26 outputs, the per-muscle ones in [`MUSCLES`] order.
    fn set_arm26_outputs(&mut self, o: &Outputs) {
        self.theta = o.theta;
        self.theta_dot = o.theta_dot;
        self.tau_human = o.tau_human;
        self.activation = o.activation;
        self.fiber_length = o.fiber_length;
        self.tendon_force = o.tendon_force;
        self.moment_arm = o.moment_arm;
        self.fiber_velocity = o.fiber_velocity;
    }
}

/// The plant once initialized.
// One plant per instance, never moved around: boxing the big variant would only add an
// indirection to every step.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Plant {
    PointMass(PointMassArm),
    Muscles(MusclePlant),
}

/// The arm FMU's model: the arm26 physics (built once per instance, when first needed)
/// and the plant once initialized.
#[derive(Debug, Clone)]
pub struct ArmFmu {
    arm26: Option<Arc<Arm26Model>>,
    /// arm26 changed to a subject other than arm26's own, built when first needed.
    subject_model: Option<(Subject, Arc<Arm26Model>)>,
    /// The subject the current arm26 plant was built for (saved with the state).
    plant_subject: Subject,
    plant: Option<Plant>,
    /// The sensor once initialized.
    sensor: Option<Sensor>,
    /// Whether theta was outside its nominal range at the last communication point (the
    /// warning is logged on the way out, once per excursion).
    out_of_range: bool,
}

fn invalid(message: String) -> ModelError {
    ModelError::error(format!("arm parameters refused: {message}"))
}

impl ArmFmu {
    /// The arm26 physics, built on first use.
    fn arm26(&mut self) -> Result<Arc<Arm26Model>, ModelError> {
        if self.arm26.is_none() {
            let m = muscle_plant::build_model()
                .map_err(|e| ModelError::error(format!("arm: cannot build arm26: {e}")))?;
            self.arm26 = Some(Arc::new(m));
        }
        Ok(self.arm26.clone().expect("just built"))
    }

    /// The physics of `subject`: arm26's own (shared) when it is arm26, else arm26
    /// changed to it (kept for the next call with the same subject).
    fn model_for(&mut self, subject: &Subject) -> Result<Arc<Arm26Model>, ModelError> {
        let base = self.arm26()?;
        if subject.is_arm26() {
            return Ok(base);
        }
        subject.validate(&muscle_plant::MUSCLES).map_err(invalid)?;
        match &self.subject_model {
            Some((s, m)) if s == subject => Ok(m.clone()),
            _ => {
                let m = Arc::new(subject.apply(&base));
                self.subject_model = Some((*subject, m.clone()));
                Ok(m)
            }
        }
    }

    /// The plant at its start state for the current variables.
    fn start_plant(&mut self, vars: &ArmVars, ctx: &Context<'_>) -> Result<Plant, ModelError> {
        match vars.model {
            MODEL_ARM26 => {
                let model = self.model_for(&vars.subject())?;
                if let Some((name, v)) = [
                    ("theta_start", vars.theta_start),
                    ("theta_dot_start", vars.theta_dot_start),
                ]
                .into_iter()
                .find(|(_, v)| !v.is_finite())
                {
                    return Err(invalid(format!("{name} must be finite, got {v}")));
                }
                MusclePlant::new(
                    model,
                    ctx.time(),
                    vars.theta_start,
                    vars.theta_dot_start,
                    &vars.excitation,
                )
                .map(Plant::Muscles)
                .map_err(invalid)
            }
            MODEL_POINT_MASS => PointMassArm::new(vars.point_mass_params())
                .map(Plant::PointMass)
                .map_err(invalid),
            other => Err(invalid(format!(
                "model = {other}; expected {MODEL_ARM26} (arm26 muscle plant) or \
                 {MODEL_POINT_MASS} (point mass)"
            ))),
        }
    }

    /// The state of the point-mass plant, or the full arm26 state (tests, diagnostics).
    pub fn arm26_state(&self) -> Option<&arm26::State> {
        match &self.plant {
            Some(Plant::Muscles(p)) => Some(p.state()),
            _ => None,
        }
    }

    /// The sensor at the start, reading the plant's start outputs already in `vars`.
    fn start_sensor(vars: &ArmVars, ctx: &Context<'_>) -> Result<Sensor, ModelError> {
        Sensor::new(vars.sensor_params(), ctx.time(), vars.theta, vars.theta_dot).map_err(invalid)
    }

    fn write_outputs(plant: &Plant, vars: &mut ArmVars, t: f64) {
        match plant {
            Plant::PointMass(p) => {
                let [theta, theta_dot] = p.state();
                vars.theta = theta;
                vars.theta_dot = theta_dot;
                vars.tau_human = p.tau_human(t);
                let z = [0.0; N_MUSCLES];
                vars.activation = z;
                vars.fiber_length = z;
                vars.tendon_force = z;
                vars.moment_arm = z;
                vars.fiber_velocity = z;
            }
            Plant::Muscles(p) => vars.set_arm26_outputs(&p.outputs(&vars.arm26_inputs())),
        }
    }
}

/// The bounds of a restored sensor's time and last reading (those of the plant state's
/// time, theta and theta_dot).
const SENSOR_FIELDS: [Field; 3] = [
    Field::new("sensor reading time", f64::MIN, f64::MAX),
    Field::new("theta_measured", -1e3, 1e3),
    Field::new("theta_dot_measured", -1e4, 1e4),
];

/// The largest communication step `fmi2DoStep` takes (s): 10 s, 10,000 times the
/// paper's 1 ms. The integrators subdivide any step, so the limit bounds the work of
/// one call (and thus how long a master waits for it), not the accuracy.
pub const MAX_STEP: f64 = 10.0;

impl Model for ArmFmu {
    const MAX_STEP: f64 = MAX_STEP;

    type Variables = ArmVars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "exo-cosim elbow arm",
            model_identifier: "arm",
            description: "Forearm about the elbow driven by the robot torque: OpenSim's arm26 \
                          with six Thelen 2003 muscles driven by excitations (default, the \
                          plant of Ibarra, Moussa, Lauber, ACC 2024), or the point mass of \
                          their eq. 23 with a parametric human torque (model = 2)",
            author: Some("exo-cosim contributors"),
            version: env!("CARGO_PKG_VERSION"),
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 20.0,
                step_size: 1e-3,
                tolerance: None,
            },
        }
    }

    fn new(_vars: &ArmVars) -> Self {
        ArmFmu {
            arm26: None,
            subject_model: None,
            plant_subject: Subject::default(),
            plant: None,
            sensor: None,
            out_of_range: false,
        }
    }

    fn exit_initialization(
        &mut self,
        vars: &mut ArmVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        let plant = self.start_plant(vars, ctx)?;
        Self::write_outputs(&plant, vars, ctx.time());
        let sensor = Self::start_sensor(vars, ctx)?;
        vars.set_reading(sensor.reading());
        self.sensor = Some(sensor);
        self.plant_subject = vars.subject();
        self.out_of_range = false;
        self.plant = Some(plant);
        self.check_range(ctx, ctx.time());
        Ok(())
    }

    fn calculate_values(
        &mut self,
        vars: &mut ArmVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        match (&self.plant, &self.sensor, ctx.mode()) {
            (Some(p), Some(s), Mode::Step | Mode::Terminated) => {
                Self::write_outputs(p, vars, ctx.time());
                vars.set_reading(s.reading());
            }
            // Before initialization is over the parameters may still change: the
            // outputs are those of a plant and a sensor at the start state with the
            // current values.
            _ => {
                let fresh = self.start_plant(vars, ctx)?;
                Self::write_outputs(&fresh, vars, ctx.time());
                let sensor = Self::start_sensor(vars, ctx)?;
                vars.set_reading(sensor.reading());
            }
        }
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut ArmVars,
        ctx: &Context<'_>,
        step: f64,
    ) -> Result<(), ModelError> {
        let t = ctx.time();
        // The true state at t + step, which the sensor reads.
        let [theta, theta_dot] = match self.plant.as_mut() {
            None => return Err(ModelError::error("arm: do_step before initialization")),
            Some(Plant::PointMass(p)) => {
                p.step(t, step, vars.tau_robot);
                let [theta, theta_dot] = p.state();
                if !(theta.is_finite() && theta_dot.is_finite()) {
                    return Err(ModelError::error(format!(
                        "arm: the state is no longer finite after the step from t = {t} \
                         (tau_robot = {})",
                        vars.tau_robot
                    )));
                }
                [theta, theta_dot]
            }
            Some(Plant::Muscles(p)) => {
                let u = vars.arm26_inputs();
                muscle_plant::check_excitations(&u.excitation)
                    .map_err(|e| ModelError::error(format!("arm: at t = {t}: {e}")))?;
                let out = p.step(t, step, &u).map_err(|e| {
                    let msg = format!("arm: step from t = {t} by {step} s: {e}");
                    match e {
                        // The state is still at t: a master may retry (smaller step).
                        arm26::Error::Integration(_) => ModelError::discard(msg),
                        _ => ModelError::error(msg),
                    }
                })?;
                vars.set_arm26_outputs(&out);
                [out.theta, out.theta_dot]
            }
        };
        let sensor = self
            .sensor
            .as_mut()
            .ok_or_else(|| ModelError::error("arm: do_step before initialization"))?;
        let reading = sensor.read(t + step, theta, theta_dot);
        vars.set_reading(reading);
        self.check_range(ctx, t + step);
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        out.bool(self.out_of_range);
        match &self.plant {
            None => out.i32(0),
            Some(Plant::PointMass(p)) => {
                out.i32(MODEL_POINT_MASS);
                fmi2_slave::state_record::save(out, p.params());
                out.f64s(&p.state());
            }
            Some(Plant::Muscles(p)) => {
                out.i32(MODEL_ARM26);
                out.f64s(&p.save());
                // The subject the plant was built for (strength.<m>, hand_load_mass).
                fmi2_slave::state_record::save(out, &self.plant_subject);
            }
        }
        // The sensor (present whenever the plant is), with the parameters it was made
        // with.
        if let Some(s) = &self.sensor {
            fmi2_slave::state_record::save(out, s.params());
            let (rng, values) = s.save();
            out.u64(rng);
            out.f64s(&values);
        }
    }

    fn restore_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        let out_of_range = input.bool()?;
        self.plant = match input.i32()? {
            0 => None,
            MODEL_POINT_MASS => {
                let params: PointMassParams = fmi2_slave::state_record::restore(input)
                    .map_err(|e| StateError(format!("arm parameters: {e}")))?;
                let mut plant = PointMassArm::new(params)
                    .map_err(|e| StateError(format!("arm parameters: {e}")))?;
                let x = input.f64_array::<2>()?;
                // theta and theta_dot: the bounds of the arm26 record.
                for ((field, _), &v) in muscle_plant::SAVED_FIELDS[1..3].iter().zip(&x) {
                    field.check(v, None)?;
                }
                plant.set_state(x);
                Some(Plant::PointMass(plant))
            }
            MODEL_ARM26 => {
                let v = input.f64_array::<SAVED_LEN>()?;
                let subject: Subject = fmi2_slave::state_record::restore(input)
                    .map_err(|e| StateError(format!("arm subject: {e}")))?;
                let model = self
                    .model_for(&subject)
                    .map_err(|e| StateError(e.message))?;
                self.plant_subject = subject;
                Some(Plant::Muscles(
                    MusclePlant::restore(model, &v).map_err(StateError)?,
                ))
            }
            other => return Err(StateError(format!("arm state: unknown plant tag {other}"))),
        };
        self.sensor = match self.plant {
            None => None,
            Some(_) => {
                let params: SensorParams = fmi2_slave::state_record::restore(input)
                    .map_err(|e| StateError(format!("arm sensor: {e}")))?;
                let rng = input.u64()?;
                let values = input.f64_array::<3>()?;
                for (field, &v) in SENSOR_FIELDS.iter().zip(&values) {
                    field.check(v, None)?;
                }
                Some(Sensor::restore(params, rng, values).map_err(StateError)?)
            }
        };
        self.out_of_range = out_of_range;
        Ok(())
    }
}

impl ArmFmu {
    /// Logs a warning when theta (arm26 plant) has just left its nominal range.
    fn check_range(&mut self, ctx: &Context<'_>, time: f64) {
        let Some(Plant::Muscles(p)) = &self.plant else {
            return;
        };
        let theta = p.state().theta;
        let range = p.model().forearm.range;
        let outside = !p.model().forearm.in_range(theta);
        if outside && !self.out_of_range {
            // Allocates (the message), once per excursion only.
            ctx.warn(&format!(
                "arm: theta = {theta:.4} rad at t = {} s is outside the nominal range {}..{} rad \
                 of r_elbow_flex; the elbow is not clamped (as in OpenSim), the simulation \
                 continues (logged once per excursion)",
                time, range[0], range[1]
            ));
        }
        self.out_of_range = outside;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::muscle_plant::MUSCLES;
    use fmi2_slave::{Logger, Variables};

    fn point_mass() -> ArmVars {
        ArmVars {
            model: MODEL_POINT_MASS,
            ..Default::default()
        }
    }

    fn initialized(vars: &mut ArmVars, logger: &Logger) -> ArmFmu {
        let mut m = ArmFmu::new(vars);
        m.exit_initialization(vars, &Context::new(0.0, Mode::Initialization, logger))
            .unwrap();
        m
    }

    #[test]
    fn table_obeys_the_standard() {
        let table = ArmVars::table();
        assert_eq!(table.check(), Ok(()));
        assert_eq!(table.by_vr(31).unwrap().name, "human_amplitude[2]");
        assert!(table.by_name("tau_robot").is_some());
        for m in MUSCLES {
            for q in [
                "excitation",
                "activation",
                "fiber_length",
                "tendon_force",
                "moment_arm",
            ] {
                assert!(table.by_name(&format!("{q}.{m}")).is_some(), "{q}.{m}");
            }
        }
        assert_eq!(ArmVars::default().model, MODEL_ARM26);
    }

    #[test]
    fn every_output_an_input_moves_at_initialization_declares_it() {
        // The per-muscle declarations (`depends_on: [excitation[i]]`) are checked here
        // against the model: moving one muscle's excitation before initialization may
        // only move outputs that declare that excitation (or all of them).
        let logger = Logger::silent("test");
        let table = ArmVars::table();
        let real = |v: &fmi2_slave::Variable<ArmVars>, vars: &ArmVars| match v.get(vars) {
            fmi2_slave::Value::Real(x) => x,
            other => panic!("{other:?}"),
        };
        let outputs: Vec<_> = table
            .variables()
            .iter()
            .filter(|v| v.causality == fmi2_slave::Causality::Output)
            .filter(|v| v.var_type == fmi2_slave::VarType::Real)
            .collect();
        let mut base = ArmVars::default();
        initialized(&mut base, &logger);
        let mut moved = 0;
        for input in table
            .variables()
            .iter()
            .filter(|v| v.causality == fmi2_slave::Causality::Input)
        {
            let mut vars = ArmVars::default();
            let old = real(input, &vars);
            assert!(input.set(&mut vars, fmi2_slave::Value::Real(old + 0.05)));
            initialized(&mut vars, &logger);
            for out in &outputs {
                if real(out, &vars) != real(out, &base) {
                    moved += 1;
                    assert_ne!(
                        out.depends_on_variable(input),
                        Some(false),
                        "{} moves with {} but does not declare it",
                        out.name,
                        input.name
                    );
                }
            }
        }
        // The check saw dependencies at all (each excitation moves its own activation).
        assert!(moved >= MUSCLES.len(), "{moved}");
        // And one muscle's output does not declare another muscle's input.
        let activation = table.by_name("activation.TRIlong").unwrap();
        assert_eq!(
            activation.depends_on_variable(table.by_name("excitation.TRIlong").unwrap()),
            Some(true)
        );
        assert_eq!(
            activation.depends_on_variable(table.by_name("excitation.BRA").unwrap()),
            Some(false)
        );
    }

    #[test]
    fn start_values_give_the_issue_profile() {
        let p = ArmVars::default().point_mass_params();
        for t in [0.0_f64, 1.3, 7.0] {
            let expected = 1.2 * (0.9 * t + 0.4).sin() + 0.6 * (2.3 * t).sin();
            assert!((p.human.at(t) - expected).abs() < 1e-15);
        }
        assert_eq!((p.inertia, p.gravity_torque), (0.0705, 2.727));
        assert_eq!(ArmVars::default().excitation, DEFAULT_EXCITATION);
    }

    #[test]
    fn hooks_step_the_plant_and_report_human_torque_at_the_current_time() {
        let logger = Logger::silent("test");
        let mut vars = ArmVars {
            theta_start: 0.4,
            ..point_mass()
        };
        let mut m = initialized(&mut vars, &logger);
        vars.tau_robot = 1.0;
        m.do_step(&mut vars, &Context::new(0.0, Mode::Step, &logger), 0.01)
            .unwrap();
        m.calculate_values(&mut vars, &Context::new(0.01, Mode::Step, &logger))
            .unwrap();
        let mut direct = PointMassArm::new(vars.point_mass_params()).unwrap();
        direct.step(0.0, 0.01, 1.0);
        assert_eq!([vars.theta, vars.theta_dot], direct.state());
        assert_eq!(vars.tau_human, direct.tau_human(0.01));
        assert_ne!(vars.theta, 0.4);
        assert_eq!(vars.tendon_force[3], 0.0);
    }

    #[test]
    fn arm26_hooks_match_the_physics_stepped_directly() {
        let logger = Logger::silent("test");
        let mut vars = ArmVars {
            theta_start: 1.2,
            theta_dot_start: 0.3,
            ..Default::default()
        };
        vars.excitation = [0.02, 0.03, 0.04, 0.2, 0.25, 0.3];
        // In initialization mode the outputs are those of the equilibrated start state.
        let mut m = ArmFmu::new(&vars);
        m.calculate_values(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap();
        let model = muscle_plant::build_model().unwrap();
        let mut s = model
            .equilibrate(1.2, 0.3, &[0.02, 0.03, 0.04, 0.2, 0.25, 0.3])
            .unwrap();
        let o = model.outputs(&s, &vars.arm26_inputs());
        assert_eq!((vars.theta, vars.theta_dot), (1.2, 0.3));
        assert_eq!(vars.tau_human, o.tau_human);
        assert_eq!(vars.fiber_length[5], o.fiber_length[5]);
        assert_eq!(vars.activation[2], 0.04);
        m.exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap();
        let h = 2e-3;
        for k in 0..100 {
            let t = k as f64 * h;
            vars.tau_robot = (3.0 * t).sin();
            let ctx = Context::new(t, Mode::Step, &logger);
            m.do_step(&mut vars, &ctx, h).unwrap();
            let mut u = vars.arm26_inputs();
            u.excitation = [0.02, 0.03, 0.04, 0.2, 0.25, 0.3];
            s.time = t;
            model.advance(&mut s, h, &u).unwrap();
        }
        m.calculate_values(&mut vars, &Context::new(0.2, Mode::Step, &logger))
            .unwrap();
        let o = model.outputs(&s, &vars.arm26_inputs());
        assert_eq!((vars.theta, vars.theta_dot), (s.theta, s.theta_dot));
        assert_eq!(vars.tau_human, o.tau_human);
        let names_ok = o.tendon_force[3] == vars.tendon_force[3]
            && o.moment_arm[0] == vars.moment_arm[0]
            && o.activation[4] == vars.activation[4];
        assert!(names_ok, "per-muscle outputs go to their own variables");
        assert!(
            (vars.tau_human
                - o.moment_arm
                    .iter()
                    .zip(o.tendon_force)
                    .map(|(r, f)| r * f)
                    .sum::<f64>())
            .abs()
                < 1e-12
        );
        assert!((vars.theta - 1.2).abs() > 1e-3, "the arm moved");
    }

    #[test]
    fn saved_state_round_trips_and_truncation_is_an_error() {
        let logger = Logger::silent("test");
        let subject = ArmVars {
            strength: [1.0, 1.0, 1.0, 0.7, 1.0, 1.0],
            hand_load_mass: 1.0,
            ..Default::default()
        };
        for base in [point_mass(), ArmVars::default(), subject] {
            let mut vars = ArmVars {
                inertia: 0.05,
                theta_start: 0.7,
                ..base
            };
            let mut m = initialized(&mut vars, &logger);
            m.do_step(&mut vars, &Context::new(0.0, Mode::Step, &logger), 0.1)
                .unwrap();
            let mut w = StateWriter::new();
            m.save_state(&mut w);
            let bytes = w.into_bytes();
            let mut back = ArmFmu::new(&ArmVars::default());
            let mut r = StateReader::new(&bytes);
            back.restore_state(&mut r).unwrap();
            r.finish().unwrap();
            // Both continue identically.
            let (mut v1, mut v2) = (vars.clone(), vars.clone());
            for k in 1..20 {
                let ctx = Context::new(0.1 + (k - 1) as f64 * 0.01, Mode::Step, &logger);
                m.do_step(&mut v1, &ctx, 0.01).unwrap();
                back.do_step(&mut v2, &ctx, 0.01).unwrap();
                let c = Context::new(0.1 + k as f64 * 0.01, Mode::Step, &logger);
                m.calculate_values(&mut v1, &c).unwrap();
                back.calculate_values(&mut v2, &c).unwrap();
                assert_eq!(v1, v2, "model {}", vars.model);
            }
            let mut r = StateReader::new(&bytes[..bytes.len() - 1]);
            assert!(ArmFmu::new(&vars).restore_state(&mut r).is_err());
        }
    }

    #[test]
    fn bad_parameter_is_refused() {
        let logger = Logger::silent("test");
        let mut vars = ArmVars {
            inertia: -1.0,
            ..point_mass()
        };
        let err = ArmFmu::new(&vars)
            .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap_err();
        assert!(err.message.contains("inertia"), "{}", err.message);
        let mut vars = ArmVars {
            model: 7,
            ..Default::default()
        };
        let err = ArmFmu::new(&vars)
            .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap_err();
        assert!(err.message.contains("model = 7"), "{}", err.message);
        let mut vars = ArmVars {
            excitation: [0.05, 0.05, 0.05, 0.05, 0.05, -0.1],
            ..Default::default()
        };
        let err = ArmFmu::new(&vars)
            .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
            .unwrap_err();
        assert!(err.message.contains("excitation.BRA"), "{}", err.message);
    }

    #[test]
    fn excitation_out_of_range_in_a_step_is_an_error() {
        let logger = Logger::silent("test");
        let mut vars = ArmVars::default();
        let mut m = initialized(&mut vars, &logger);
        vars.excitation[3] = 1.01;
        let err = m
            .do_step(&mut vars, &Context::new(0.0, Mode::Step, &logger), 1e-3)
            .unwrap_err();
        assert_eq!(err.severity, fmi2_slave::Severity::Error);
        assert!(
            err.message.contains("excitation.BIClong = 1.01"),
            "{}",
            err.message
        );
    }

    #[test]
    fn leaving_the_nominal_range_is_flagged_once_per_excursion() {
        let logger = Logger::silent("test");
        // Released below 0 with the muscles relaxed: theta < 0 from the start.
        let mut vars = ArmVars {
            theta_start: -0.05,
            ..Default::default()
        };
        let mut m = initialized(&mut vars, &logger);
        assert!(m.out_of_range);
        // Pushed back into range by the robot, then out again past full flexion.
        let mut entered = 0;
        let mut was = m.out_of_range;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            vars.tau_robot = if t < 1.0 { 3.0 } else { 8.0 };
            m.do_step(&mut vars, &Context::new(t, Mode::Step, &logger), 1e-3)
                .unwrap();
            if m.out_of_range && !was {
                entered += 1;
            }
            was = m.out_of_range;
        }
        assert!(entered >= 1, "theta {}", m.arm26_state().unwrap().theta);
        assert!(m.arm26_state().unwrap().theta > 2.269);
    }
}
