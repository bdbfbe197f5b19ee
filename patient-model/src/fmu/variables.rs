//! The variable table: the one source of truth for the FMU's interface and its
//! `modelDescription.xml`, and what the hooks read from it.

use super::*;

fmi2_slave::variables! {
    /// Variables of the patient FMU.
    pub struct PatientVars {
        theta: f64 {
            vr: 0, name: "theta", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad",
            description: "Elbow angle (proprioception; from the arm)",
        },
        theta_dot: f64 {
            vr: 1, name: "theta_dot", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s",
            description: "Elbow angular velocity (proprioception; from the arm)",
        },
        theta_d: f64 {
            vr: 2, name: "theta_d", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad",
            description: "Desired elbow angle: the movement the patient is asked to make (from the controller)",
        },
        theta_d_dot: f64 {
            vr: 3, name: "theta_d_dot", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s",
            description: "Desired elbow angular velocity (from the controller)",
        },
        fiber_length: [f64; N_MUSCLES] {
            vr: 10, name: "fiber_length", keys: &MUSCLES, causality: Input, variability: Continuous,
            start: [0.0; N_MUSCLES],
            unit: "m",
            description: "Fibre length l_M of {key} (muscle spindle; from the arm FMU's output of the same name)",
        },
        fiber_velocity: [f64; N_MUSCLES] {
            vr: 20, name: "fiber_velocity", keys: &MUSCLES, causality: Input, variability: Continuous,
            start: [0.0; N_MUSCLES],
            unit: "m/s",
            description: "Fibre velocity l_M' of {key}, lengthening positive (muscle spindle; from the arm FMU's output of the same name)",
        },
        excitation: [f64; N_MUSCLES] {
            vr: 30, name: "excitation", keys: &MUSCLES, causality: Output, variability: Continuous,
            description: "Excitation u of {key} in [0, 1] sent to the arm: voluntary plus reflex",
            depends_on: [],
        },
        reflex_excitation: [f64; N_MUSCLES] {
            vr: 40, name: "reflex_excitation", keys: &MUSCLES, causality: Output, variability: Continuous,
            description: "Stretch-reflex part of the excitation of {key}",
            depends_on: [],
        },
        voluntary_torque: f64 {
            vr: 50, name: "voluntary_torque", causality: Output, variability: Continuous,
            unit: "N.m",
            description: "Torque the patient means to produce (effort included, before the drive and fatigue caps), positive flexes",
            depends_on: [],
        },
        effort: f64 {
            vr: 51, name: "effort", causality: Output, variability: Continuous,
            description: "Current voluntary effort level E in [0, 1] (1 unless slacking_rate > 0)",
            depends_on: [],
        },
        feedback_delay: f64 {
            vr: 60, name: "feedback_delay", causality: Parameter, variability: Fixed,
            start: FEEDBACK_DELAY, unit: "s",
            description: "Transcortical delay of the voluntary angle and velocity feedback (Franklin and Wolpert 2011: about 100 ms)",
        },
        reflex_delay: f64 {
            vr: 61, name: "reflex_delay", causality: Parameter, variability: Fixed,
            start: REFLEX_DELAY, unit: "s",
            description: "Spinal delay of the stretch reflex (short-latency response, 20-30 ms, Matthews 1991)",
        },
        voluntary_drive: f64 {
            vr: 62, name: "voluntary_drive", causality: Parameter, variability: Fixed,
            start: 1.0,
            description: "Cap of the voluntary excitation in [0, 1]: 0 relaxed or paralysed, 1 healthy",
        },
        cocontraction: f64 {
            vr: 63, name: "cocontraction", causality: Parameter, variability: Fixed,
            start: 0.0,
            description: "Co-contraction level in [0, 1]: equal and opposite torque of both groups as a fraction of the weaker group's capacity",
        },
        spasticity: f64 {
            vr: 64, name: "spasticity", causality: Parameter, variability: Fixed,
            start: 0.0,
            description: "Spasticity in [0, 1]: lowers the stretch-reflex threshold and raises its gain",
        },
        fatigue_rate: f64 {
            vr: 65, name: "fatigue_rate", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "1/s",
            description: "Fatigue rate F of the three-compartment model (Xia and Frey Law 2008); 0 disables fatigue (elbow: 0.00912, Frey-Law et al. 2012)",
        },
        recovery_rate: f64 {
            vr: 66, name: "recovery_rate", causality: Parameter, variability: Fixed,
            start: RECOVERY_RATE, unit: "1/s",
            description: "Recovery rate R of the three-compartment model (elbow, Frey-Law et al. 2012)",
        },
        slacking_rate: f64 {
            vr: 67, name: "slacking_rate", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "1/s",
            description: "Forgetting rate of the error-based effort adaptation (Emken et al. 2007); 0 keeps the effort at 1",
        },
        slacking_error: f64 {
            vr: 68, name: "slacking_error", causality: Parameter, variability: Fixed,
            start: 0.05, unit: "rad",
            description: "Tracking error at which the adapted effort settles at 1 (chosen)",
        },
        noise: f64 {
            vr: 69, name: "noise", causality: Parameter, variability: Fixed,
            start: 0.0,
            description: "Signal-dependent motor noise: standard deviation of the voluntary excitation as a fraction of it (Harris and Wolpert 1998); 0 disables it",
        },
        seed: i32 {
            vr: 70, name: "seed", causality: Parameter, variability: Fixed,
            start: 1,
            description: "Seed of the noise generator (SplitMix64): the same seed gives the same run bit for bit",
        },
        model_inertia: f64 {
            vr: 71, name: "model_inertia", causality: Parameter, variability: Fixed,
            start: MODEL_INERTIA, unit: "kg.m2",
            description: "Internal model: forearm inertia about the elbow (arm26: 0.0706)",
        },
        model_gravity_torque: f64 {
            vr: 72, name: "model_gravity_torque", causality: Parameter, variability: Fixed,
            start: MODEL_GRAVITY_TORQUE, unit: "N.m",
            description: "Internal model: gravity torque of the forearm at the horizontal (arm26: 2.727)",
        },
        feedback_stiffness: f64 {
            vr: 73, name: "feedback_stiffness", causality: Parameter, variability: Fixed,
            start: 3.0, unit: "N.m/rad",
            description: "Gain K_p on the delayed angle error (chosen for a stable loop with feedback_delay)",
        },
        feedback_damping: f64 {
            vr: 74, name: "feedback_damping", causality: Parameter, variability: Fixed,
            start: 0.5, unit: "N.m.s/rad",
            description: "Gain K_d on the delayed velocity error (chosen for a stable loop with feedback_delay)",
        },
        reflex_threshold: f64 {
            vr: 75, name: "reflex_threshold", causality: Parameter, variability: Fixed,
            start: 1.5,
            description: "Stretch-reflex threshold rho_h of a healthy subject, as a fraction of each fibre's length range (beyond the range: no reflex)",
        },
        spastic_threshold: f64 {
            vr: 76, name: "spastic_threshold", causality: Parameter, variability: Fixed,
            start: 0.4,
            description: "Stretch-reflex threshold rho_s at spasticity 1 (inside the range)",
        },
        reflex_gain: f64 {
            vr: 77, name: "reflex_gain", causality: Parameter, variability: Fixed,
            start: 1.0,
            description: "Stretch-reflex gain k_h of a healthy subject (excitation per unit of stretch beyond the threshold)",
        },
        spastic_gain: f64 {
            vr: 78, name: "spastic_gain", causality: Parameter, variability: Fixed,
            start: 4.0,
            description: "Stretch-reflex gain k_s at spasticity 1",
        },
        reflex_velocity_gain: f64 {
            vr: 79, name: "reflex_velocity_gain", causality: Parameter, variability: Fixed,
            start: 0.1, unit: "s",
            description: "Velocity sensitivity mu of the dynamic threshold (lambda model: lambda* = lambda - mu v)",
        },
        feedforward_lead: f64 {
            vr: 80, name: "feedforward_lead", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "s",
            description: "How far ahead the feedforward takes the desired motion, to make up for the muscles' activation lag (chosen)",
        },
    }
}

impl PatientVars {
    /// The patient's parameters these variables hold.
    pub fn params(&self) -> PatientParams {
        PatientParams {
            voluntary: VoluntaryParams {
                inertia: self.model_inertia,
                gravity_torque: self.model_gravity_torque,
                stiffness: self.feedback_stiffness,
                damping: self.feedback_damping,
            },
            reflex: ReflexParams {
                threshold_healthy: self.reflex_threshold,
                threshold_spastic: self.spastic_threshold,
                gain_healthy: self.reflex_gain,
                gain_spastic: self.spastic_gain,
                velocity_gain: self.reflex_velocity_gain,
                spasticity: self.spasticity,
            },
            feedback_delay: self.feedback_delay,
            reflex_delay: self.reflex_delay,
            voluntary_drive: self.voluntary_drive,
            cocontraction: self.cocontraction,
            fatigue_rate: self.fatigue_rate,
            recovery_rate: self.recovery_rate,
            slacking_rate: self.slacking_rate,
            slacking_error: self.slacking_error,
            noise: self.noise,
            feedforward_lead: self.feedforward_lead,
            // Every i32 is a seed: its two's-complement bits.
            seed: self.seed as u32 as u64,
        }
    }

    /// The sensed inputs.
    pub fn sensed(&self) -> Sensed {
        Sensed {
            theta: self.theta,
            theta_dot: self.theta_dot,
            theta_d: self.theta_d,
            theta_d_dot: self.theta_d_dot,
            fiber_length: self.fiber_length,
            fiber_velocity: self.fiber_velocity,
        }
    }

    /// Sets the sensed inputs (tests, other hosts).
    pub fn set_sensed(&mut self, s: &Sensed) {
        self.theta = s.theta;
        self.theta_dot = s.theta_dot;
        self.theta_d = s.theta_d;
        self.theta_d_dot = s.theta_d_dot;
        self.fiber_length = s.fiber_length;
        self.fiber_velocity = s.fiber_velocity;
    }

    pub(super) fn set_outputs(&mut self, o: &Outputs) {
        self.excitation = o.excitation;
        self.reflex_excitation = o.reflex_excitation;
        self.voluntary_torque = o.voluntary_torque;
        self.effort = o.effort;
    }
}
