//! The variable table: the one source of truth for the FMU's interface and its
//! `modelDescription.xml`, and what the hooks read from it.

use super::*;
use fmi2_slave::variables::{concat_deps, Dep};

/// What the gain design reads (the nominal model, the parameter ranges, the requested
/// rates and bounds, the user gains): the gains in use and every certified figure
/// depend on exactly these.
#[rustfmt::skip] // one line per kind of input, not one per name
const DESIGN_INPUTS: [Dep; 24] = fmi2_slave::deps![
    m, l, g, z_min, z_max,
    m_min, m_max, l_min, l_max,
    controller_decay_rate, observer_decay_rate, hinf_gamma, tau_max, coupled_observer_decay,
    initial_error_max, initial_error_rate_max, feedforward_reserve,
    synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user,
];

/// The design and the assist-as-needed level it is blended down to.
const DESIGN_AND_ASSIST: [Dep; DESIGN_INPUTS.len() + 2] = concat_deps(
    &DESIGN_INPUTS,
    &fmi2_slave::deps![assistance_mode, lambda_min],
);

/// What the robot torque reads in the step: the design, the measured and desired
/// motion, the observer's start and the assist-as-needed law's settings.
#[rustfmt::skip] // one line per kind of input, not one per name
const TAU_ROBOT_INPUTS: [Dep; DESIGN_INPUTS.len() + 20] = concat_deps(
    &DESIGN_INPUTS,
    &fmi2_slave::deps![
        theta, theta_dot,
        theta_d_in, theta_d_dot_in, theta_d_ddot_in, reference_from_inputs,
        reference_amplitude, reference_omega, reference_phase, reference_offset,
        tau_human_hat_start,
        assistance_mode, assistance_source, lambda_min, lambda_start, error_band,
        forgetting_factor, error_gain, amplitude_scale_min, speed_scale_min,
    ],
);

fmi2_slave::variables! {
    /// Variables of the controller FMU.
    pub struct ControllerVars {
        theta: f64 {
            vr: 0, name: "theta", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad",
            description: "Measured elbow angle",
        },
        theta_dot: f64 {
            vr: 1, name: "theta_dot", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s",
            description: "Measured elbow angular velocity",
        },
        theta_d_in: f64 {
            vr: 2, name: "theta_d_in", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad",
            description: "Desired elbow angle, used when reference_from_inputs is true",
        },
        theta_d_dot_in: f64 {
            vr: 3, name: "theta_d_dot_in", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s",
            description: "Desired elbow angular velocity, used when reference_from_inputs is true",
        },
        theta_d_ddot_in: f64 {
            vr: 4, name: "theta_d_ddot_in", causality: Input, variability: Continuous,
            start: 0.0, unit: "rad/s2",
            description: "Desired elbow angular acceleration, used when reference_from_inputs is true",
        },
        tau_robot: f64 {
            vr: 10, name: "tau_robot", causality: Output, variability: Continuous,
            unit: "N.m",
            description: "Robot torque at the elbow, computed-torque law (24) with PDC feedback",
            depends_on: TAU_ROBOT_INPUTS,
        },
        tau_human_hat: f64 {
            vr: 11, name: "tau_human_hat", causality: Output, variability: Continuous,
            unit: "N.m",
            description: "Human torque estimated by the Takagi-Sugeno observer",
            depends_on: [tau_human_hat_start],
        },
        theta_d: f64 {
            vr: 12, name: "theta_d", causality: Output, variability: Continuous,
            unit: "rad",
            description: "Desired elbow angle in use",
            depends_on: [
                theta_d_in, reference_amplitude, reference_omega, reference_phase,
                reference_offset, reference_from_inputs,
            ],
        },
        theta_hat: f64 {
            vr: 13, name: "theta_hat", causality: Output, variability: Continuous,
            unit: "rad",
            description: "Elbow angle estimated by the observer",
            depends_on: [theta_hat_start],
        },
        theta_dot_hat: f64 {
            vr: 14, name: "theta_dot_hat", causality: Output, variability: Continuous,
            unit: "rad/s",
            description: "Elbow angular velocity estimated by the observer",
            depends_on: [theta_dot_hat_start],
        },
        m: f64 {
            vr: 20, name: "m", causality: Parameter, variability: Fixed,
            start: 1.53, unit: "kg",
            description: "Nominal forearm mass of the controller model",
        },
        l: f64 {
            vr: 21, name: "l", causality: Parameter, variability: Fixed,
            start: 0.21, unit: "m",
            description: "Nominal distance from the elbow to the point mass",
        },
        g: f64 {
            vr: 22, name: "g", causality: Parameter, variability: Fixed,
            start: 9.81, unit: "m/s2",
            description: "Gravitational acceleration of the controller model",
        },
        z_min: f64 {
            vr: 23, name: "z_min", causality: Parameter, variability: Fixed,
            start: -0.217,
            description: "Lower sector bound of the premise sin(theta)/theta (vertex 0)",
        },
        z_max: f64 {
            vr: 24, name: "z_max", causality: Parameter, variability: Fixed,
            start: 1.0,
            description: "Upper sector bound of the premise sin(theta)/theta (vertex 1)",
        },
        reference_amplitude: f64 {
            vr: 25, name: "reference_amplitude", causality: Parameter, variability: Fixed,
            start: 1.57, unit: "rad",
            description: "Amplitude A of theta_d = A sin(w t + phi) + c",
        },
        reference_omega: f64 {
            vr: 26, name: "reference_omega", causality: Parameter, variability: Fixed,
            start: 1.0, unit: "1/s",
            description: "Angular frequency w of theta_d = A sin(w t + phi) + c (rad/s)",
        },
        reference_phase: f64 {
            vr: 27, name: "reference_phase", causality: Parameter, variability: Fixed,
            start: 1.5 * std::f64::consts::PI, unit: "rad",
            description: "Phase phi of theta_d = A sin(w t + phi) + c",
        },
        reference_offset: f64 {
            vr: 28, name: "reference_offset", causality: Parameter, variability: Fixed,
            start: 1.5, unit: "rad",
            description: "Offset c of theta_d = A sin(w t + phi) + c",
        },
        reference_from_inputs: bool {
            vr: 29, name: "reference_from_inputs", causality: Parameter, variability: Fixed,
            start: false,
            description: "Take theta_d and its derivatives from the inputs theta_d_in, theta_d_dot_in, theta_d_ddot_in instead of the sine",
        },
        theta_hat_start: f64 {
            vr: 30, name: "theta_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "rad",
            description: "Initial observer estimate of the elbow angle",
        },
        theta_dot_hat_start: f64 {
            vr: 31, name: "theta_dot_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "rad/s",
            description: "Initial observer estimate of the elbow angular velocity",
        },
        tau_human_hat_start: f64 {
            vr: 32, name: "tau_human_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m",
            description: "Initial observer estimate of the human torque",
        },
        tau_human_dot_hat_start: f64 {
            vr: 33, name: "tau_human_dot_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m/s",
            description: "Initial observer estimate of the human torque's first derivative",
        },
        tau_human_ddot_hat_start: f64 {
            vr: 34, name: "tau_human_ddot_hat_start", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m/s2",
            description: "Initial observer estimate of the human torque's second derivative",
        },
        synthesize_gains: bool {
            vr: 70, name: "synthesize_gains", causality: Parameter, variability: Fixed,
            start: true,
            description: "Synthesize F0, F1, L0, L1 at initialization from m, l, g, z_min, z_max and the decay rates (LMIs (6)-(7) and (19)); false: use F0_user ... L1_user, checked by the same certificates",
        },
        controller_decay_rate: f64 {
            vr: 71, name: "controller_decay_rate", causality: Parameter, variability: Fixed,
            start: 30.0, unit: "1/s",
            description: "Decay rate requested from the controller synthesis (tracking error)",
        },
        observer_decay_rate: f64 {
            vr: 72, name: "observer_decay_rate", causality: Parameter, variability: Fixed,
            start: 15.0, unit: "1/s",
            description: "Decay rate requested from the observer synthesis (estimation error)",
        },
        controller_decay_certified: f64 {
            vr: 73, name: "controller_decay_certified", causality: CalculatedParameter,
            variability: Fixed, unit: "1/s",
            description: "Largest tracking-error decay rate certified for F0, F1 by a common Lyapunov matrix (all vertex pairs, Tanaka relaxation); 0 if stability is not certified",
            depends_on: DESIGN_INPUTS,
        },
        observer_decay_certified: f64 {
            vr: 74, name: "observer_decay_certified", causality: CalculatedParameter,
            variability: Fixed, unit: "1/s",
            description: "Largest estimation-error decay rate certified for L0, L1 by a common Lyapunov matrix; 0 if stability is not certified; with coupled_observer_decay > 0, the decay rate certified for the loop of law and observer at every corner of the ranges",
            depends_on: DESIGN_INPUTS,
        },
        max_certified_step: f64 {
            vr: 75, name: "max_certified_step", causality: CalculatedParameter,
            variability: Fixed, unit: "s",
            description: "Largest communication step for which the sampled-data loop (inputs held over the step) is stable at every vertex pair, searched in [1e-5, 1] s; 0 if none; a longer step is warned",
            depends_on: DESIGN_INPUTS,
        },
        f0_1: f64 {
            vr: 40, name: "F0[1]", causality: CalculatedParameter, variability: Fixed,
            unit: "N.m/rad",
            description: "PDC gain F0 in use on the tracking error e (vertex z_min): synthesized, or F0_user[1] when synthesize_gains is false",
            depends_on: DESIGN_INPUTS,
        },
        f0_2: f64 {
            vr: 41, name: "F0[2]", causality: CalculatedParameter, variability: Fixed,
            unit: "N.m.s/rad",
            description: "PDC gain F0 in use on the tracking error rate e' (vertex z_min): synthesized, or F0_user[2] when synthesize_gains is false",
            depends_on: DESIGN_INPUTS,
        },
        f1_1: f64 {
            vr: 42, name: "F1[1]", causality: CalculatedParameter, variability: Fixed,
            unit: "N.m/rad",
            description: "PDC gain F1 in use on the tracking error e (vertex z_max): synthesized, or F1_user[1] when synthesize_gains is false",
            depends_on: DESIGN_INPUTS,
        },
        f1_2: f64 {
            vr: 43, name: "F1[2]", causality: CalculatedParameter, variability: Fixed,
            unit: "N.m.s/rad",
            description: "PDC gain F1 in use on the tracking error rate e' (vertex z_max): synthesized, or F1_user[2] when synthesize_gains is false",
            depends_on: DESIGN_INPUTS,
        },
        l0: [[f64; 2]; 5] {
            vr: 50, name: "L0", causality: CalculatedParameter, variability: Fixed,
            description: "Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h', tau_h''), column j = output error (theta, theta_dot), SI units",
            depends_on: DESIGN_INPUTS,
        },
        l1: [[f64; 2]; 5] {
            vr: 60, name: "L1", causality: CalculatedParameter, variability: Fixed,
            description: "Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h', tau_h''), column j = output error (theta, theta_dot), SI units",
            depends_on: DESIGN_INPUTS,
        },
        f0_user_1: f64 {
            vr: 80, name: "F0_user[1]", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m/rad",
            description: "User PDC gain F0 on the tracking error e (vertex z_min), used only when synthesize_gains is false",
        },
        f0_user_2: f64 {
            vr: 81, name: "F0_user[2]", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m.s/rad",
            description: "User PDC gain F0 on the tracking error rate e' (vertex z_min), used only when synthesize_gains is false",
        },
        f1_user_1: f64 {
            vr: 82, name: "F1_user[1]", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m/rad",
            description: "User PDC gain F1 on the tracking error e (vertex z_max), used only when synthesize_gains is false",
        },
        f1_user_2: f64 {
            vr: 83, name: "F1_user[2]", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m.s/rad",
            description: "User PDC gain F1 on the tracking error rate e' (vertex z_max), used only when synthesize_gains is false",
        },
        l0_user: [[f64; 2]; 5] {
            vr: 90, name: "L0_user", causality: Parameter, variability: Fixed,
            start: [[0.0; 2]; 5],
            description: "User observer gain L0 (vertex z_min), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h', tau_h''), column j = output error (theta, theta_dot), SI units",
        },
        l1_user: [[f64; 2]; 5] {
            vr: 100, name: "L1_user", causality: Parameter, variability: Fixed,
            start: [[0.0; 2]; 5],
            description: "User observer gain L1 (vertex z_max), used only when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h', tau_h''), column j = output error (theta, theta_dot), SI units",
        },
        assistance_mode: i32 {
            vr: 120, name: "assistance_mode", causality: Parameter, variability: Fixed,
            start: 0,
            description: "0: the paper's law (24); 1: assist-as-needed (error band, assistance level adapted per cycle, trajectory adaptation; the gains are then synthesized over the levels [lambda_min, 1])",
        },
        assistance_source: i32 {
            vr: 121, name: "assistance_source", causality: Parameter, variability: Fixed,
            start: 0,
            description: "What drives the assistance level in assist-as-needed: 0 the human-torque estimate against the needed torque and the error outside the band; 1 the error outside the band only (Emken et al. 2007, the baseline)",
        },
        lambda_min: f64 {
            vr: 122, name: "lambda_min", causality: Parameter, variability: Fixed,
            start: 0.1,
            description: "Smallest assistance level, in (0, 1] (design choice; the controller LMIs are solved over [lambda_min, 1])",
        },
        lambda_start: f64 {
            vr: 123, name: "lambda_start", causality: Parameter, variability: Fixed,
            start: 1.0,
            description: "Assistance level of the first cycle, in [lambda_min, 1] (full help to start: design choice)",
        },
        error_band: f64 {
            vr: 124, name: "error_band", causality: Parameter, variability: Fixed,
            start: 0.2, unit: "rad",
            description: "Half-width of the error band (tunnel) inside which the feedback yields to the patient (design choice: wider than the healthy patient model's own tracking error, 0.115 rad RMS)",
        },
        forgetting_factor: f64 {
            vr: 125, name: "forgetting_factor", causality: Parameter, variability: Fixed,
            start: 0.6,
            description: "Forgetting factor f per cycle of the assistance update (form of Emken et al. 2007; value a design choice), in [0, 1)",
        },
        error_gain: f64 {
            vr: 126, name: "error_gain", causality: Parameter, variability: Fixed,
            start: 4.0,
            description: "Gain g (per rad) of the assistance update on the cycle's RMS error outside the band (design choice)",
        },
        amplitude_scale_min: f64 {
            vr: 127, name: "amplitude_scale_min", causality: Parameter, variability: Fixed,
            start: 1.0,
            description: "Therapist's bound: smallest amplitude scale of the built-in sine in assist-as-needed, in (0, 1] (1: amplitude not adapted)",
        },
        speed_scale_min: f64 {
            vr: 128, name: "speed_scale_min", causality: Parameter, variability: Fixed,
            start: 1.0,
            description: "Therapist's bound: smallest speed scale of the built-in sine in assist-as-needed, in (0, 1] (1: speed not adapted)",
        },
        f_lambda_min: [[f64; 2]; 2] {
            vr: 130, name: "F_lambda_min", causality: CalculatedParameter, variability: Fixed,
            description: "Assist-as-needed: PDC gains at the level lambda_min, row k = vertex (z_min, z_max), column = (e, e'); F0, F1 are those at full assistance and the law blends them linearly in the level; equal to F0, F1 when assistance_mode = 0",
            depends_on: DESIGN_AND_ASSIST,
        },
        assistance_level: f64 {
            vr: 140, name: "assistance_level", causality: Output, variability: Continuous,
            description: "Assistance level lambda scaling the robot's torque (1 when assistance_mode = 0)",
        },
        required_torque: f64 {
            vr: 141, name: "required_torque", causality: Output, variability: Continuous,
            unit: "N.m",
            description: "Torque the desired movement needs in the controller's model, m l^2 theta_d'' + m g l sin(theta_d)",
            depends_on: [
                theta_d_ddot_in, theta_d_in, m, l, g, reference_amplitude, reference_omega,
                reference_phase, reference_offset, reference_from_inputs,
            ],
        },
        patient_capacity: f64 {
            vr: 142, name: "patient_capacity", causality: Output, variability: Continuous,
            description: "Assist-as-needed: the patient's estimated share of the needed torque over the last cycle, clamp(sum tau_human_hat required_torque / sum required_torque^2, 0, 1) (0 before the first cycle and when assistance_mode = 0)",
        },
        band_time_fraction: f64 {
            vr: 143, name: "band_time_fraction", causality: Output, variability: Continuous,
            description: "Assist-as-needed: fraction of the time so far with |theta_d - theta| inside error_band (0 when assistance_mode = 0)",
        },
        cycle_tracking_rms: f64 {
            vr: 144, name: "cycle_tracking_rms", causality: Output, variability: Continuous,
            unit: "rad",
            description: "Assist-as-needed: RMS of theta_d - theta over the last cycle",
        },
        cycle_human_share: f64 {
            vr: 145, name: "cycle_human_share", causality: Output, variability: Continuous,
            description: "Assist-as-needed: estimated human share of the work over the last cycle, sum |tau_human_hat| / (sum |tau_human_hat| + sum |tau_robot|)",
        },
        m_min: f64 {
            vr: 150, name: "m_min", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "kg",
            description: "Robust design: smallest forearm mass the gains must serve; 0 (default): m. With m_min = m_max = m and l_min = l_max = l, hinf_gamma = 0 and tau_max = 0 the design is the nominal one, bit for bit; otherwise the PDC gains are lmi::robust's, with the corners of (g/l, 1/(m l^2)) over the ranges as parameter vertices beside the premise vertices in Tanaka's relaxed LMIs (Tanaka and Wang 2001, robust stabilisation). m must lie in [m_min, m_max]",
        },
        m_max: f64 {
            vr: 151, name: "m_max", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "kg",
            description: "Robust design: largest forearm mass the gains must serve; 0 (default): m (see m_min)",
        },
        l_min: f64 {
            vr: 152, name: "l_min", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "m",
            description: "Robust design: smallest elbow to centre-of-mass distance the gains must serve; 0 (default): l; l must lie in [l_min, l_max] (see m_min)",
        },
        l_max: f64 {
            vr: 153, name: "l_max", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "m",
            description: "Robust design: largest elbow to centre-of-mass distance the gains must serve; 0 (default): l (see m_min)",
        },
        hinf_gamma: f64 {
            vr: 154, name: "hinf_gamma", causality: Parameter, variability: Fixed,
            start: 0.0,
            description: "Robust design: required bound (rad per N.m) on the L2 gain from the disturbance torque (torque-estimation error, model mismatch) to the angle error, certified over the ranges by the bounded real lemma in LMI form; 0 (default): minimised when tau_max > 0 (bisection under the input bound), else not an objective (high gain makes it as small as wished) and only certified for the decay-rate design",
        },
        tau_max: f64 {
            vr: 155, name: "tau_max", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m",
            description: "Actuator limit: |tau_robot| is saturated at tau_max (a warning, once, names the time it is first reached), and the design uses Tanaka and Wang's (2001) input-constraint LMIs: the PDC feedback stays within tau_max less feedforward_reserve on an invariant ellipsoid containing the box of initial errors (initial_error_max, initial_error_rate_max); 0 (default): no limit",
        },
        initial_error_max: f64 {
            vr: 156, name: "initial_error_max", causality: Parameter, variability: Fixed,
            start: 0.05, unit: "rad",
            description: "Input-bound design (tau_max > 0): half-width of the box of initial angle errors |theta_d - theta| inside the certified region (design choice, elbow-lmi/examples/robust-elbow.toml)",
        },
        initial_error_rate_max: f64 {
            vr: 157, name: "initial_error_rate_max", causality: Parameter, variability: Fixed,
            start: 0.5, unit: "rad/s",
            description: "Input-bound design (tau_max > 0): half-width of the box of initial velocity errors inside the certified region (design choice, elbow-lmi/examples/robust-elbow.toml)",
        },
        feedforward_reserve: f64 {
            vr: 158, name: "feedforward_reserve", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "N.m",
            description: "Input-bound design (tau_max > 0): the part of tau_max reserved for the feedforward m l^2 theta_d'' + m g l sin(theta_d) - tau_human_hat, the feedback getting the rest; 0 (default): the feedforward's peak over the built-in sine (the human-torque estimate not reserved); required (> 0) with reference_from_inputs",
        },
        coupled_observer_decay: f64 {
            vr: 162, name: "coupled_observer_decay", causality: Parameter, variability: Fixed,
            start: 0.0, unit: "1/s",
            description: "Robust design: > 0 designs the observer gains for the loop of the law and the nominal observer over the parameter ranges (lmi::coupled: under mismatch the torque estimate couples them, and the separation principle fails), which then decays at this rate at every corner, around rest; observer_decay_certified is that loop's certified rate. observer_decay_rate is then not used. 0 (default): the observer of LMI (19) at observer_decay_rate, the nominal model's. Needs the robust design (ranges wider than m, l)",
        },
        observer_output: i32 {
            vr: 161, name: "observer_output", causality: Parameter, variability: Fixed,
            start: 1,
            description: "What the observer measures: 1 = angle and velocity (the paper's, default), 2 = angle only (the theta_dot input is not read; the law feeds back theta_dot_hat); 2 needs synthesize_gains and the nominal design",
        },
        gamma_certified: f64 {
            vr: 160, name: "gamma_certified", causality: Output, variability: Discrete,
            description: "Robust design: L2 gain (rad per N.m) from the disturbance torque to the angle error certified for F0, F1 over the parameter ranges by the bounded real lemma (re-verified from its Lyapunov matrix); 0 when the design is the nominal one (no H-infinity certificate computed)",
        },
        theta_d_dot: f64 {
            vr: 110, name: "theta_d_dot", causality: Output, variability: Continuous,
            unit: "rad/s",
            description: "Desired elbow angular velocity in use (for a patient FMU asked to make the movement)",
            depends_on: [
                theta_d_dot_in, reference_amplitude, reference_omega, reference_phase,
                reference_offset, reference_from_inputs,
            ],
        },
    }
}

impl ControllerVars {
    /// The controller parameters these variables hold.
    pub fn params(&self) -> ControllerParams {
        ControllerParams {
            model: NominalModel {
                mass: self.m,
                length: self.l,
                gravity: self.g,
            },
            bounds: PremiseBounds {
                z_min: self.z_min,
                z_max: self.z_max,
            },
            reference: SineReference {
                amplitude: self.reference_amplitude,
                omega: self.reference_omega,
                phase: self.reference_phase,
                offset: self.reference_offset,
            },
            reference_from_inputs: self.reference_from_inputs,
            // The gains in use: the calculated parameters F0 ... L1, written by
            // `ControllerVars::use_design` from a synthesis or from the user's gains.
            gains: self.gains_in_use(),
            observer_start: [
                self.theta_hat_start,
                self.theta_dot_hat_start,
                self.tau_human_hat_start,
                self.tau_human_dot_hat_start,
                self.tau_human_ddot_hat_start,
            ],
            assist: (self.assistance_mode == 1).then(|| AssistParams {
                source: AssistanceSource::from_code(self.assistance_source)
                    .unwrap_or(AssistanceSource::TorqueEstimate),
                lambda_min: self.lambda_min,
                lambda_start: self.lambda_start,
                band: self.error_band,
                forgetting: self.forgetting_factor,
                error_gain: self.error_gain,
                amplitude_scale_min: self.amplitude_scale_min,
                speed_scale_min: self.speed_scale_min,
                f_lambda_min: self.f_lambda_min,
            }),
            tau_max: self.tau_max,
            angle_only: self.observer_output == 2,
        }
    }

    /// The parameter ranges of the robust design, each `0` replaced by the point value
    /// (`m` or `l`).
    pub fn ranges(&self) -> elbow_lmi::robust::ParameterRanges {
        let or = |v: f64, point: f64| if v == 0.0 { point } else { v };
        elbow_lmi::robust::ParameterRanges {
            m_min: or(self.m_min, self.m),
            m_max: or(self.m_max, self.m),
            l_min: or(self.l_min, self.l),
            l_max: or(self.l_max, self.l),
        }
    }

    /// Whether the robust design runs: ranges wider than the point values, an L2-gain
    /// bound or an actuator limit. Otherwise the design is the nominal one, bit for bit.
    pub fn is_robust(&self) -> bool {
        let r = self.ranges();
        !(r.m_min == self.m && r.m_max == self.m && r.l_min == self.l && r.l_max == self.l)
            || self.hinf_gamma != 0.0
            || self.tau_max != 0.0
    }

    /// What the robust design is asked for (see [`RobustRequest`]), or why the
    /// parameters cannot ask it, naming the parameter.
    pub fn robust_request(&self) -> Result<RobustRequest, ControllerError> {
        let r = self.ranges();
        for (name, v) in [
            ("m_min", self.m_min),
            ("m_max", self.m_max),
            ("l_min", self.l_min),
            ("l_max", self.l_max),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControllerError::Parameter(format!(
                    "{name} must be finite and > 0 (0: the point value), got {v}"
                )));
            }
        }
        for (x, lo, hi, what) in [
            (self.m, r.m_min, r.m_max, "m"),
            (self.l, r.l_min, r.l_max, "l"),
        ] {
            if !(lo <= x && x <= hi) {
                return Err(ControllerError::Parameter(format!(
                    "the nominal {what} = {x} must lie in [{what}_min, {what}_max] = [{lo}, {hi}]"
                )));
            }
        }
        if !(self.coupled_observer_decay.is_finite() && self.coupled_observer_decay >= 0.0) {
            return Err(ControllerError::Parameter(format!(
                "coupled_observer_decay must be finite and >= 0 1/s (0: the nominal observer), \
                 got {}",
                self.coupled_observer_decay
            )));
        }
        if !(self.tau_max.is_finite() && self.tau_max >= 0.0) {
            return Err(ControllerError::Parameter(format!(
                "tau_max must be finite and >= 0 N.m (0: no limit), got {}",
                self.tau_max
            )));
        }
        if !(self.feedforward_reserve.is_finite() && self.feedforward_reserve >= 0.0) {
            return Err(ControllerError::Parameter(format!(
                "feedforward_reserve must be finite and >= 0 N.m (0: the built-in sine's \
                 feedforward peak), got {}",
                self.feedforward_reserve
            )));
        }
        let feedback_max = if self.tau_max > 0.0 {
            let reserve = if self.feedforward_reserve > 0.0 {
                self.feedforward_reserve
            } else if self.reference_from_inputs {
                return Err(ControllerError::Parameter(
                    "tau_max > 0 with reference_from_inputs needs feedforward_reserve > 0: \
                     the feedforward's peak of a reference from the inputs is not known at \
                     initialization"
                        .into(),
                ));
            } else {
                feedforward_peak(&self.params().model, &self.params().reference)
            };
            Some(feedback_bound(self.tau_max, reserve)?)
        } else {
            None
        };
        Ok(RobustRequest {
            ranges: r,
            hinf_gamma: self.hinf_gamma,
            coupled_observer_decay: self.coupled_observer_decay,
            feedback_max,
            initial_errors: [self.initial_error_max, self.initial_error_rate_max],
        })
    }

    /// Checks the integer switches, naming the parameter (the rest is checked by
    /// [`ControllerParams::validate`]).
    pub fn check_switches(&self) -> Result<(), ControllerError> {
        if !matches!(self.assistance_mode, 0 | 1) {
            return Err(ControllerError::Parameter(format!(
                "assistance_mode must be 0 (the paper's law) or 1 (assist-as-needed), got {}",
                self.assistance_mode
            )));
        }
        AssistanceSource::from_code(self.assistance_source)?;
        match self.observer_output {
            1 => {}
            2 => {
                let not_with = if !self.synthesize_gains {
                    Some("synthesize_gains = false (user gains are certified for both outputs)")
                } else if self.assistance_mode == 1 {
                    Some("assistance_mode = 1")
                } else if self.is_robust() {
                    Some("the robust design (m_min ... l_max, hinf_gamma or tau_max)")
                } else {
                    None
                };
                if let Some(what) = not_with {
                    return Err(ControllerError::Parameter(format!(
                        "observer_output = 2 (angle only) is not available with {what}: \
                         the angle-only observer is synthesized for the nominal design"
                    )));
                }
            }
            other => {
                return Err(ControllerError::Parameter(format!(
                    "observer_output must be 1 (angle and velocity) or 2 (angle only), got {other}"
                )))
            }
        }
        if self.coupled_observer_decay != 0.0 && !self.is_robust() {
            return Err(ControllerError::Parameter(format!(
                "coupled_observer_decay = {} designs the observer for a range of forearms: it \
                 needs the robust design's ranges (m_min ... l_max wider than m, l)",
                self.coupled_observer_decay
            )));
        }
        if self.is_robust() {
            if self.assistance_mode == 1 {
                return Err(ControllerError::Parameter(
                    "the robust design (m_min ... l_max wider than m, l, hinf_gamma or \
                     tau_max) is not available with assistance_mode = 1: the \
                     assist-as-needed gains are synthesized over the assistance levels on \
                     the nominal model only"
                        .into(),
                ));
            }
            if !self.synthesize_gains {
                return Err(ControllerError::Parameter(
                    "the robust design (m_min ... l_max wider than m, l, hinf_gamma or \
                     tau_max) needs synthesize_gains = true: user gains are certified on \
                     the nominal model only"
                        .into(),
                ));
            }
            self.robust_request()?;
        }
        Ok(())
    }

    /// The gains in use (the calculated parameters `F0[1]` ... `L1[5,2]`).
    pub fn gains_in_use(&self) -> Gains {
        Gains::from_arrays(
            [[self.f0_1, self.f0_2], [self.f1_1, self.f1_2]],
            [self.l0, self.l1],
        )
    }

    /// The user's gains (`F0_user[1]` ... `L1_user[5,2]`).
    pub fn user_gains(&self) -> Gains {
        Gains::from_arrays(
            [
                [self.f0_user_1, self.f0_user_2],
                [self.f1_user_1, self.f1_user_2],
            ],
            [self.l0_user, self.l1_user],
        )
    }

    /// What the synthesis (or the check of the user's gains) is asked for.
    pub fn design_request(&self) -> DesignRequest {
        DesignRequest {
            model: NominalModel {
                mass: self.m,
                length: self.l,
                gravity: self.g,
            },
            bounds: PremiseBounds {
                z_min: self.z_min,
                z_max: self.z_max,
            },
            controller_decay: self.controller_decay_rate,
            observer_decay: self.observer_decay_rate,
        }
    }

    /// Writes a design into the calculated parameters: the gains in use and their
    /// certificates.
    pub fn use_design(&mut self, d: &CertifiedGains) {
        let g = &d.gains;
        [self.f0_1, self.f0_2] = g.f[0];
        [self.f1_1, self.f1_2] = g.f[1];
        for (out, l) in [&mut self.l0, &mut self.l1].into_iter().zip(&g.l) {
            for (i, row) in out.iter_mut().enumerate() {
                *row = [l[(i, 0)], l[(i, 1)]];
            }
        }
        self.f_lambda_min = d.f_lambda_min.unwrap_or(g.f);
        self.gamma_certified = d.gamma.unwrap_or(0.0);
        self.controller_decay_certified = d.controller_decay;
        self.observer_decay_certified = d.observer_decay;
        self.max_certified_step = d.max_certified_step.unwrap_or(0.0);
    }

    /// The inputs that decide the design: everything [`Self::design_request`] and the
    /// gain source read, compared bit for bit to reuse a design.
    pub(super) fn design_key(&self) -> DesignKey {
        let mut key = vec![
            self.m,
            self.l,
            self.g,
            self.z_min,
            self.z_max,
            self.controller_decay_rate,
            self.observer_decay_rate,
        ];
        if self.assistance_mode == 1 {
            key.push(self.lambda_min);
        }
        key.push(f64::from(self.observer_output));
        key.extend([
            self.m_min,
            self.m_max,
            self.l_min,
            self.l_max,
            self.hinf_gamma,
            self.tau_max,
            self.coupled_observer_decay,
            self.initial_error_max,
            self.initial_error_rate_max,
            self.feedforward_reserve,
        ]);
        if self.tau_max > 0.0 && self.feedforward_reserve == 0.0 {
            // the reserve is then the built-in sine's feedforward peak
            key.extend([
                self.reference_amplitude,
                self.reference_omega,
                self.reference_offset,
                f64::from(u8::from(self.reference_from_inputs)),
            ]);
        }
        if !self.synthesize_gains {
            let u = self.user_gains();
            key.extend(u.f.iter().flatten());
            key.extend(u.l.iter().flat_map(|l| l.iter().copied()));
        }
        DesignKey {
            synthesize: self.synthesize_gains,
            assisted: self.assistance_mode == 1,
            values: key.into_iter().map(f64::to_bits).collect(),
        }
    }

    /// The user gain parameters that are not zero (ignored while synthesizing), by name.
    pub(super) fn nonzero_user_gains(&self) -> Vec<String> {
        let u = self.user_gains();
        let mut names = Vec::new();
        for (k, f) in u.f.iter().enumerate() {
            for (j, v) in f.iter().enumerate() {
                if *v != 0.0 {
                    names.push(format!("F{k}_user[{}]", j + 1));
                }
            }
        }
        for (k, l) in u.l.iter().enumerate() {
            for i in 0..5 {
                for j in 0..2 {
                    if l[(i, j)] != 0.0 {
                        names.push(format!("L{k}_user[{},{}]", i + 1, j + 1));
                    }
                }
            }
        }
        names
    }

    /// The inputs currently set.
    pub fn inputs(&self) -> ControllerInputs {
        ControllerInputs {
            theta: self.theta,
            theta_dot: self.theta_dot,
            reference: ReferenceSample {
                theta: self.theta_d_in,
                theta_dot: self.theta_d_dot_in,
                theta_ddot: self.theta_d_ddot_in,
            },
        }
    }
}
