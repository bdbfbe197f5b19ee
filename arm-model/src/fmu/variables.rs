//! The variable table: the one source of truth for the FMU's interface and its
//! `modelDescription.xml`, and what the hooks read from it.

use super::*;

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
        path_geometry: i32 {
            vr: 120, name: "path_geometry", causality: Parameter, variability: Fixed,
            start: PATHS_TABLE,
            description: "arm26 only: 1 = every muscle path computed exactly at each evaluation (OpenSim's algorithm), 2 = lengths and moment arms from a Chebyshev table of the exact paths within 1e-13 m, exact where it does not answer (default: the same runs to 3e-15 rad, less than half the instructions per step)",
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

    pub(super) fn set_reading(&mut self, [angle, velocity]: [f64; 2]) {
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
    pub(super) fn set_arm26_outputs(&mut self, o: &Outputs) {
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
