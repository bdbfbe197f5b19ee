//! The controller's FMI 2.0 model: its variable table (the one source of truth for the
//! FMU's interface and `modelDescription.xml`) and the hooks of [`fmi2_slave::Model`].
//! The `fmu-controller` cdylib exports it with `fmi2_slave::export_fmu!`.
//!
//! Timing (see [`crate::controller`]): `tau_robot` at a communication point depends
//! directly on the inputs set there (`theta`, `theta_dot`, and the reference inputs when
//! `reference_from_inputs` is true) and on the observer state; the estimates depend on
//! the state only. `fmi2DoStep` advances the observer with the inputs held.

use crate::assist::{AssistParams, AssistState, AssistanceSource};
use crate::controller::{Controller, ControllerInputs, ControllerParams};
use crate::design::{
    feedback_bound, feedforward_peak, CertifiedGains, DesignRequest, GainSource, RobustRequest,
};
use crate::gains::Gains;
use crate::nominal::NominalModel;
use crate::premise::PremiseBounds;
use crate::reference::{ReferenceSample, SineReference};
use elbow_lmi::elbow::ObserverOutput;
use fmi2_slave::{
    Context, DefaultExperiment, Field, LogCategory, Mode, Model, ModelError, ModelInfo, StateError,
    StateReader, StateWriter,
};

/// The model's equations, for the FMU's `documentation/index.html`.
pub const EQUATIONS_HTML: &str = r#"<p>Reference (built in, unless <code>reference_from_inputs</code>):</p>
<pre>theta_d(t) = reference_amplitude sin(reference_omega t + reference_phase) + reference_offset</pre>
<p>Premise and memberships (vertex 0: <code>z_min</code>, vertex 1: <code>z_max</code>; clamped to [0, 1] with a
warning, once, when z leaves the sector):</p>
<pre>z = sin(theta)/theta,   w0 = (z_max - z)/(z_max - z_min),   w1 = 1 - w0</pre>
<p>Computed-torque law with PDC feedback (eq. 24 of Ibarra, Moussa, Lauber, ACC 2024):</p>
<pre>e = theta_d - theta,   e' = theta_d' - theta_dot
u = w0 (F0[1] e + F0[2] e') + w1 (F1[1] e + F1[2] e')
tau_robot = m l^2 theta_d'' - u + m g l sin(theta_d) - tau_human_hat</pre>
<p>Takagi-Sugeno observer of x = (theta, theta', tau_h, tau_h', tau_h''), measured y = (theta, theta_dot):</p>
<pre>x_hat' = sum_i w_i (A_i x_hat + B tau_robot + L_i (y - C x_hat))
A_i = [[0, 1, 0, 0, 0], [-(g/l) z_i, 0, 1/(m l^2), 0, 0], [0, 0, 0, 1, 0], [0, 0, 0, 0, 1], [0, 0, 0, 0, 0]]
B = (0, 1/(m l^2), 0, 0, 0),   C = [I_2 0],   z_0 = z_min,   z_1 = z_max</pre>
<p>(The paper prints g/l for the entry 1/(m l^2); the published gains meet the decay rate 15 only with 1/(m l^2).)</p>
<p>Gains (parameter <code>synthesize_gains</code>, default true): at fmi2ExitInitializationMode the FMU solves,
with Clarabel, the PDC controller LMIs (6)-(7) (Tanaka relaxation, decay rate <code>controller_decay_rate</code>) on the
vertices A_i = [[0, 1], [-(g/l) z_i, 0]], B = (0, 1/(m l^2)), and the observer LMI (19) (decay rate
<code>observer_decay_rate</code>, default 15) on the A_i above; every gain is re-verified by an independent certificate.
An infeasible request fails fmi2ExitInitializationMode with fmi2Error and the solver's message (what was asked, what
is achievable). With <code>synthesize_gains = false</code> the gains are the parameters <code>F0_user[1]</code> ...
<code>L1_user[5,2]</code>, certified by the same checker (a warning says what cannot be proven). The gains in use are the
calculated parameters <code>F0[1]</code> ... <code>L1[5,2]</code>, with <code>controller_decay_certified</code>,
<code>observer_decay_certified</code> and <code>max_certified_step</code>, the largest communication step for which the
sampled-data loop (inputs held over the step, every vertex pair) is stable; a longer step is warned once.</p>
<p>Angle-only observer (<code>observer_output = 2</code>; 1, the default, measures angle and velocity): y = theta,
C = [1 0 0 0 0], the observer LMI (19) solved for 5x1 gains, written as the first column of L0, L1 (the second is
0); the <code>theta_dot</code> input is not read and the law takes e' = theta_d' - theta_dot_hat, the observer's
velocity. <code>max_certified_step</code> is then that of the loop in which the law feeds back the estimated velocity
(lmi's sampled-data model). The paper's future work: a joint encoder is enough (connect the arm FMU's
<code>theta_measured</code>). Needs <code>synthesize_gains = true</code>, the nominal design and
<code>assistance_mode = 0</code>.</p>
<p>Integration over a communication step [t, t + h]: the measurement y(t), the premise and tau_robot(t) are held,
the observer is then linear over the step and is advanced exactly,
x_hat(t + h) = Phi x_hat(t) + Gamma with [[Phi, Gamma], [0, 1]] = exp(h [[M, v], [0, 0]]),
M = sum_i w_i (A_i - L_i C), v = B tau_robot + sum_i w_i L_i y: stable for any step.</p>
<p>Assist-as-needed (<code>assistance_mode = 1</code>; 0, the default, is the law above unchanged). Error band
(virtual tunnel, Banala et al. 2009; bounded error, Pehlivan, Losey, O'Malley 2016), assistance level lambda scaling
the robot's torque, adapted once per reference cycle 2 pi/(reference_omega speed_scale) with a forgetting factor
(Emken et al. 2007), and the built-in sine's amplitude and speed adapted within the therapist's bounds:</p>
<pre>e_x = e - clamp(e, -error_band, error_band),   x_e = (e_x, e') outside the band, 0 inside
u = sum_j v_j(lambda) sum_i w_i F_ji x_e       (F_0j: F_lambda_min, F_1j: F0, F1; v linear in lambda on [lambda_min, 1])
required_torque = m l^2 theta_d'' + m g l sin(theta_d)
tau_robot = lambda (required_torque - u - tau_human_hat)
c_i = clamp(sum tau_human_hat required_torque / sum required_torque^2, 0, 1),   E_i = RMS of e_x over cycle i
lambda_{i+1} = clamp(f lambda_i + (1 - f)(1 - c_i) + g E_i, lambda_min, 1)     (assistance_source = 0)
lambda_{i+1} = clamp(f lambda_i + g E_i, lambda_min, 1)                        (assistance_source = 1, error only)
s_{i+1} = clamp(f s_i + (1 - f)(s_min + (1 - s_min) c_i), s_min, 1)            (amplitude and speed scales)
theta_d = c + A sin(phi) + s_A A (sin(psi) - sin(phi)),   psi = phi + reference_omega s_w (t - t_i)</pre>
<p>f = <code>forgetting_factor</code>, g = <code>error_gain</code>. The gains are synthesized with the controller LMIs at
every vertex of premise x {lambda_min, 1} (the robot's input scaled by lambda), one Lyapunov matrix for all, so
<code>controller_decay_certified</code> holds at every level and while lambda changes; user gains are used at every
level and certified over the range (a warning names the smallest certifiable lambda_min). An infeasible lambda_min
fails fmi2ExitInitializationMode naming the smallest feasible level. The adaptation's state (level, scales, the cycle's
start and sums, time inside the band) is part of the FMU state, each value range-checked on restore.</p>
<p>Robust design (issue 16; <code>lmi::robust</code>). The point values <code>m</code>, <code>l</code> stay the nominal model
of the feedforward and the observer; <code>m_min</code>, <code>m_max</code>, <code>l_min</code>, <code>l_max</code> (0: the point
value) give the range of forearms the gains must serve. With the ranges equal to the point values,
<code>hinf_gamma = 0</code> and <code>tau_max = 0</code> (the defaults) the design is the nominal one above, bit for bit, and
<code>gamma_certified</code> is 0. Otherwise the PDC gains solve, with one Lyapunov matrix X = P^-1:</p>
<pre>parameter vertices j: the corners of (g/l, 1/(m l^2)) over the ranges (a box containing every (m, l) of them)
Y_ik^j = He(A_i^j X + B^j M_k) + 2 alpha X,   Y_ii^j &lt; 0,   Y_ik^j + Y_ki^j &lt;= 0       (Tanaka and Wang 2001, robust PDC)
[[He(A_i^j X + B^j M_k), B^j, X C_z^T], [B^jT, -gamma, 0], [C_z X, 0, -gamma]] &lt; 0 (and the pair sums)   (bounded real lemma)
[[1, x0^T], [x0, X]] &gt;= 0 at every corner x0 of the box (initial_error_max, initial_error_rate_max),
[[X, M_k^T], [M_k, u_max^2]] &gt;= 0,   u_max = tau_max - feedforward_reserve     (Tanaka and Wang 2001, input constraints)
F_k = M_k X^-1,   C_z = [1, 0] (the angle error),   w: torque-estimation error and model mismatch (entering as B)</pre>
<p>gamma is minimised (bisection) when <code>hinf_gamma = 0</code> and <code>tau_max &gt; 0</code>, bounded when
<code>hinf_gamma &gt; 0</code>; without an input bound and with <code>hinf_gamma = 0</code> it is not an objective (with a matched
disturbance high gain makes it as small as wished) and the L2 gain of the decay-rate design is certified afterwards.
<code>gamma_certified</code> is the L2 gain re-verified from the Lyapunov matrix by closed forms; the decay rate is certified at
every corner. The feedforward reserve defaults to the peak of |m l^2 theta_d'' + m g l sin(theta_d)| over the built-in sine
(the human-torque estimate is not reserved unless <code>feedforward_reserve</code> says so); the guarantee
|u| &lt;= u_max holds on the invariant ellipsoid e^T P e &lt;= rho that contains the box, for the disturbance-free error.
With <code>tau_max &gt; 0</code> the FMU saturates |tau_robot| at tau_max whatever the law asks (the observer integrates the
saturated torque) and warns once, with the time, when saturation is first reached. The observer and
<code>max_certified_step</code> are the nominal model's. An infeasible request fails fmi2ExitInitializationMode with fmi2Error naming
what cannot be met and what can (the largest feasible decay rate, the feedback bound the box needs, or the smallest certifiable
gamma). The robust design needs <code>synthesize_gains = true</code> and <code>assistance_mode = 0</code>. (The descriptor form of Guerra,
Lauber and colleagues is not used: <code>lmi::robust</code> implements the conditions above only.)</p>
<p>Outputs at a communication point: tau_robot depends directly on theta, theta_dot (and the reference inputs);
tau_human_hat, theta_hat, theta_dot_hat are the observer estimate.</p>
<p>Largest communication step: 10 s. A longer <code>fmi2DoStep</code> is refused with fmi2Error and a message naming
this maximum (take several smaller steps).</p>
<p>FMU states: <code>fmi2DeSerializeFMUstate</code> checks, besides format, GUID and checksum (which only detects accidents),
that every restored value is finite and within its physical range: every Real variable, the instance times, the observer estimate (|theta_hat| &lt;= 1e3 rad, |theta_dot_hat| &lt;= 1e4 rad/s, |tau_human_hat| &lt;= 1e6 N.m, its derivatives &lt;= 1e9 and 1e12), <code>max_certified_step</code> &gt;= 0 and the controller parameters (checked as at fmi2ExitInitializationMode). A value outside is refused with fmi2Error naming the field.</p>
<p>No NaN or infinity leaves the FMU: <code>fmi2GetReal</code> of a value that is not finite (a model that diverged) answers
fmi2Error naming the variable, and a restored state whose outputs are not finite is refused.</p>
"#;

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
            depends_on: [
                theta, theta_dot, theta_d_in, theta_d_dot_in, theta_d_ddot_in,
                m, l, g, z_min, z_max, reference_amplitude, reference_omega,
                reference_phase, reference_offset, reference_from_inputs,
                tau_human_hat_start, controller_decay_rate, observer_decay_rate, synthesize_gains,
                f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user,
                assistance_mode, assistance_source, lambda_min, lambda_start, error_band,
                forgetting_factor, error_gain, amplitude_scale_min, speed_scale_min,
                m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max,
                initial_error_rate_max, feedforward_reserve,
            ],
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
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve],
        },
        observer_decay_certified: f64 {
            vr: 74, name: "observer_decay_certified", causality: CalculatedParameter,
            variability: Fixed, unit: "1/s",
            description: "Largest estimation-error decay rate certified for L0, L1 by a common Lyapunov matrix; 0 if stability is not certified",
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve],
        },
        max_certified_step: f64 {
            vr: 75, name: "max_certified_step", causality: CalculatedParameter,
            variability: Fixed, unit: "s",
            description: "Largest communication step for which the sampled-data loop (inputs held over the step) is stable at every vertex pair, searched in [1e-5, 1] s; 0 if none; a longer step is warned",
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve],
        },
        f0_1: f64 {
            vr: 40, name: "F0[1]", causality: CalculatedParameter, variability: Fixed,
            unit: "N.m/rad",
            description: "PDC gain F0 in use on the tracking error e (vertex z_min): synthesized, or F0_user[1] when synthesize_gains is false",
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve],
        },
        f0_2: f64 {
            vr: 41, name: "F0[2]", causality: CalculatedParameter, variability: Fixed,
            unit: "N.m.s/rad",
            description: "PDC gain F0 in use on the tracking error rate e' (vertex z_min): synthesized, or F0_user[2] when synthesize_gains is false",
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve],
        },
        f1_1: f64 {
            vr: 42, name: "F1[1]", causality: CalculatedParameter, variability: Fixed,
            unit: "N.m/rad",
            description: "PDC gain F1 in use on the tracking error e (vertex z_max): synthesized, or F1_user[1] when synthesize_gains is false",
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve],
        },
        f1_2: f64 {
            vr: 43, name: "F1[2]", causality: CalculatedParameter, variability: Fixed,
            unit: "N.m.s/rad",
            description: "PDC gain F1 in use on the tracking error rate e' (vertex z_max): synthesized, or F1_user[2] when synthesize_gains is false",
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve],
        },
        l0: [[f64; 2]; 5] {
            vr: 50, name: "L0", causality: CalculatedParameter, variability: Fixed,
            description: "Observer gain L0 in use (vertex z_min): synthesized, or L0_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h', tau_h''), column j = output error (theta, theta_dot), SI units",
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve],
        },
        l1: [[f64; 2]; 5] {
            vr: 60, name: "L1", causality: CalculatedParameter, variability: Fixed,
            description: "Observer gain L1 in use (vertex z_max): synthesized, or L1_user when synthesize_gains is false; row i = state (theta, theta_dot, tau_h, tau_h', tau_h''), column j = output error (theta, theta_dot), SI units",
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve],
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
            depends_on: [m, l, g, z_min, z_max, controller_decay_rate, observer_decay_rate, synthesize_gains, f0_user_1, f0_user_2, f1_user_1, f1_user_2, l0_user, l1_user, m_min, m_max, l_min, l_max, hinf_gamma, tau_max, initial_error_max, initial_error_rate_max, feedforward_reserve, assistance_mode, lambda_min],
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
    pub fn robust_request(&self) -> Result<RobustRequest, String> {
        let r = self.ranges();
        for (name, v) in [
            ("m_min", self.m_min),
            ("m_max", self.m_max),
            ("l_min", self.l_min),
            ("l_max", self.l_max),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "{name} must be finite and > 0 (0: the point value), got {v}"
                ));
            }
        }
        for (x, lo, hi, what) in [
            (self.m, r.m_min, r.m_max, "m"),
            (self.l, r.l_min, r.l_max, "l"),
        ] {
            if !(lo <= x && x <= hi) {
                return Err(format!(
                    "the nominal {what} = {x} must lie in [{what}_min, {what}_max] = [{lo}, {hi}]"
                ));
            }
        }
        if !(self.tau_max.is_finite() && self.tau_max >= 0.0) {
            return Err(format!(
                "tau_max must be finite and >= 0 N.m (0: no limit), got {}",
                self.tau_max
            ));
        }
        if !(self.feedforward_reserve.is_finite() && self.feedforward_reserve >= 0.0) {
            return Err(format!(
                "feedforward_reserve must be finite and >= 0 N.m (0: the built-in sine's \
                 feedforward peak), got {}",
                self.feedforward_reserve
            ));
        }
        let feedback_max = if self.tau_max > 0.0 {
            let reserve = if self.feedforward_reserve > 0.0 {
                self.feedforward_reserve
            } else if self.reference_from_inputs {
                return Err(
                    "tau_max > 0 with reference_from_inputs needs feedforward_reserve > 0: \
                     the feedforward's peak of a reference from the inputs is not known at \
                     initialization"
                        .into(),
                );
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
            feedback_max,
            initial_errors: [self.initial_error_max, self.initial_error_rate_max],
        })
    }

    /// Checks the integer switches, naming the parameter (the rest is checked by
    /// [`ControllerParams::validate`]).
    pub fn check_switches(&self) -> Result<(), String> {
        if !matches!(self.assistance_mode, 0 | 1) {
            return Err(format!(
                "assistance_mode must be 0 (the paper's law) or 1 (assist-as-needed), got {}",
                self.assistance_mode
            ));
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
                    return Err(format!(
                        "observer_output = 2 (angle only) is not available with {what}: \
                         the angle-only observer is synthesized for the nominal design"
                    ));
                }
            }
            other => {
                return Err(format!(
                    "observer_output must be 1 (angle and velocity) or 2 (angle only), got {other}"
                ))
            }
        }
        if self.is_robust() {
            if self.assistance_mode == 1 {
                return Err(
                    "the robust design (m_min ... l_max wider than m, l, hinf_gamma or \
                     tau_max) is not available with assistance_mode = 1: the \
                     assist-as-needed gains are synthesized over the assistance levels on \
                     the nominal model only"
                        .into(),
                );
            }
            if !self.synthesize_gains {
                return Err(
                    "the robust design (m_min ... l_max wider than m, l, hinf_gamma or \
                     tau_max) needs synthesize_gains = true: user gains are certified on \
                     the nominal model only"
                        .into(),
                );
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
    fn design_key(&self) -> DesignKey {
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
    fn nonzero_user_gains(&self) -> Vec<String> {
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

/// Bit patterns of the parameters a design was computed from.
#[derive(Debug, Clone, PartialEq, Eq)]
struct DesignKey {
    synthesize: bool,
    assisted: bool,
    values: Vec<u64>,
}

/// The controller FMU's model: the [`Controller`] once initialized, the certified step of
/// its gains, and which warnings were already given.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerFmu {
    controller: Option<Controller>,
    premise_warned: bool,
    /// Whether the first saturation at `tau_max` was warned.
    saturation_warned: bool,
    /// `max_certified_step` of the gains in use (0: none), fixed at initialization.
    max_certified_step: f64,
    step_warned: bool,
    /// The design computed in initialization mode (a get of `F0[1]` or `tau_robot`
    /// there needs the gains) for the parameters of its key, reused by
    /// fmi2ExitInitializationMode and dropped there: the synthesis runs once per set of
    /// design parameters.
    pending: Option<(DesignKey, Result<CertifiedGains, String>)>,
}

fn invalid(message: String) -> ModelError {
    ModelError::error(format!("controller parameters refused: {message}"))
}

impl ControllerFmu {
    /// The design for the current parameters: synthesized or the user's gains checked,
    /// computed once per set of design parameters.
    fn design(&mut self, vars: &ControllerVars) -> Result<CertifiedGains, String> {
        let key = vars.design_key();
        if let Some((k, r)) = &self.pending {
            if *k == key {
                return r.clone();
            }
        }
        let request = vars.design_request();
        let r = match (vars.synthesize_gains, vars.assistance_mode == 1) {
            _ if vars.observer_output == 2 => request.synthesize_angle_only(),
            _ if vars.is_robust() => vars
                .robust_request()
                .and_then(|robust| request.synthesize_robust(&robust)),
            (true, false) => request.synthesize(),
            (false, false) => request.certify_user(vars.user_gains()),
            (true, true) => request.synthesize_assisted(vars.lambda_min),
            (false, true) => request.certify_user_assisted(vars.user_gains(), vars.lambda_min),
        };
        self.pending = Some((key, r.clone()));
        r
    }
}

/// The largest communication step `fmi2DoStep` takes (s): 10 s, 10,000 times the
/// paper's 1 ms and far beyond any certified step of a useful design. The exact
/// discretisation itself would go further, but the loop's spectral radius (the warning
/// for a step beyond `max_certified_step`) and the observer estimate overflow for steps
/// of hundreds of seconds (a 500 s step never returned before this limit).
pub const MAX_STEP: f64 = 10.0;

impl Model for ControllerFmu {
    const MAX_STEP: f64 = MAX_STEP;

    type Variables = ControllerVars;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "exo-cosim elbow controller",
            model_identifier: "controller",
            description: "LMI-based computed-torque controller with PDC feedback and a \
                          Takagi-Sugeno observer of the human torque for an elbow \
                          exoskeleton (Ibarra, Moussa, Lauber, ACC 2024, section IV)",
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

    fn new(_vars: &ControllerVars) -> Self {
        ControllerFmu {
            controller: None,
            premise_warned: false,
            saturation_warned: false,
            max_certified_step: 0.0,
            step_warned: false,
            pending: None,
        }
    }

    fn exit_initialization(
        &mut self,
        vars: &mut ControllerVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        // Cheap checks first: a bad reference or start value is refused before any solve.
        vars.check_switches().map_err(invalid)?;
        vars.params().validate().map_err(invalid)?;
        let design = self.design(vars).map_err(invalid)?;
        self.pending = None;
        vars.use_design(&design);
        for w in &design.warnings {
            ctx.warn(w);
        }
        if design.source == GainSource::Synthesized {
            let ignored = vars.nonzero_user_gains();
            if !ignored.is_empty() {
                ctx.warn(&format!(
                    "{} set but synthesize_gains is true: the user gains are ignored \
                     (set synthesize_gains = false to use them)",
                    ignored.join(", ")
                ));
            }
        }
        ctx.log(
            LogCategory::Events,
            &format!(
                "gains {} in {:.3} ms: certified decay rates {:.4} 1/s (controller), \
                 {:.4} 1/s (observer); largest stable communication step {} s",
                match design.source {
                    GainSource::Synthesized => "synthesized",
                    GainSource::User => "from the user, checked",
                },
                design.elapsed.as_secs_f64() * 1e3,
                design.controller_decay,
                design.observer_decay,
                vars.max_certified_step,
            ),
        );
        if let Some(g) = design.gamma {
            let r = vars.ranges();
            let mut msg = format!(
                "robust design over m in [{}, {}] kg, l in [{}, {}] m: certified L2 gain \
                 {g:.6e} rad/(N.m) from the disturbance torque to the angle error \
                 (bounded real lemma)",
                r.m_min, r.m_max, r.l_min, r.l_max
            );
            if let Some(region) = &design.region {
                msg += &format!(
                    "; |u| <= {:.6} N.m of PDC feedback (tau_max = {} N.m less the \
                     feedforward reserve) on the ellipsoid e^T P e <= {:.6e}, which holds \
                     the box of initial errors (|e| <= {} rad, |e'| <= {} rad/s) scaled by \
                     {:.4} (Tanaka and Wang's input-constraint LMIs)",
                    region.u_max,
                    vars.tau_max,
                    region.level,
                    region.initial_errors[0],
                    region.initial_errors[1],
                    region.box_scale
                );
            }
            ctx.log(LogCategory::Events, &msg);
        }
        let mut controller = Controller::new(vars.params()).map_err(invalid)?;
        controller.begin_at(ctx.time());
        self.controller = Some(controller);
        self.max_certified_step = vars.max_certified_step;
        self.step_warned = false;
        self.saturation_warned = false;
        Ok(())
    }

    fn calculate_values(
        &mut self,
        vars: &mut ControllerVars,
        ctx: &Context<'_>,
    ) -> Result<(), ModelError> {
        // Before initialization is over the parameters may still change: compute the
        // calculated parameters (the gains, synthesized once per set of design
        // parameters) and the outputs from a controller built from their current values
        // (observer at its start estimate), which is what the first step will start from.
        let fresh;
        let controller = match (&self.controller, ctx.mode()) {
            (Some(c), Mode::Step | Mode::Terminated) => c,
            _ => {
                vars.check_switches().map_err(invalid)?;
                let design = self.design(vars).map_err(invalid)?;
                vars.use_design(&design);
                fresh = Controller::new(vars.params()).map_err(invalid)?;
                &fresh
            }
        };
        let out = controller.outputs(ctx.time(), &vars.inputs());
        vars.tau_robot = out.tau_robot;
        vars.tau_human_hat = out.tau_human_hat;
        vars.theta_d = out.theta_d;
        vars.theta_d_dot = out.theta_d_dot;
        vars.theta_hat = out.theta_hat;
        vars.theta_dot_hat = out.theta_dot_hat;
        vars.assistance_level = out.assistance_level;
        vars.required_torque = out.required_torque;
        let a = controller.assist_state();
        vars.patient_capacity = a.map_or(0.0, |a| a.capacity);
        vars.band_time_fraction = a.map_or(0.0, |a| a.band_fraction());
        vars.cycle_tracking_rms = a.map_or(0.0, |a| a.cycle_tracking_rms);
        vars.cycle_human_share = a.map_or(0.0, |a| a.cycle_human_share);
        Ok(())
    }

    fn do_step(
        &mut self,
        vars: &mut ControllerVars,
        ctx: &Context<'_>,
        step: f64,
    ) -> Result<(), ModelError> {
        let controller = self
            .controller
            .as_mut()
            .ok_or_else(|| ModelError::error("controller: do_step before initialization"))?;
        if step > self.max_certified_step && !self.step_warned {
            self.step_warned = true;
            let p = controller.params();
            let request = DesignRequest {
                model: p.model,
                bounds: p.bounds,
                controller_decay: vars.controller_decay_rate,
                observer_decay: vars.observer_decay_rate,
            };
            let output = if p.angle_only {
                ObserverOutput::AngleOnly
            } else {
                ObserverOutput::AngleAndVelocity
            };
            let rho = match request.spectral_radius(&p.gains, step, output) {
                Ok(r) => format!("{r:.6}"),
                Err(e) => format!("not computed: {e}"),
            };
            ctx.warn(&format!(
                "t = {}: communication step h = {step} s exceeds max_certified_step = {} s, \
                 the largest step for which the sampled-data loop of the gains in use \
                 (inputs held over the step, every vertex pair) is certified stable; \
                 spectral radius at this h: {rho} (1 or more: unstable) (warned once)",
                ctx.time(),
                self.max_certified_step
            ));
        }
        let inputs = vars.inputs();
        let held = controller.step(ctx.time(), step, &inputs).map_err(|e| {
            ModelError::error(format!(
                "t = {}: observer step over h = {step} s: {e} (state unchanged)",
                ctx.time()
            ))
        })?;
        if held.saturated && !self.saturation_warned {
            self.saturation_warned = true;
            ctx.warn(&format!(
                "t = {}: the law asked for tau_robot beyond tau_max = {} N.m; tau_robot \
                 saturated at {} N.m (warned once, at the first saturation)",
                ctx.time(),
                vars.tau_max,
                held.tau_robot
            ));
        }
        if held.premise_clamped && !self.premise_warned {
            self.premise_warned = true;
            ctx.warn(&format!(
                "t = {}: premise sin(theta)/theta = {} with theta = {} rad is outside \
                 [z_min, z_max] = [{}, {}]; memberships clamped to the nearest vertex, \
                 the LMI guarantee does not cover this state (warned once)",
                ctx.time(),
                crate::premise::sinc(inputs.theta),
                inputs.theta,
                vars.z_min,
                vars.z_max
            ));
        }
        Ok(())
    }

    fn save_state(&self, out: &mut StateWriter) {
        out.bool(self.premise_warned);
        out.bool(self.step_warned);
        out.bool(self.saturation_warned);
        out.f64(self.max_certified_step);
        match &self.controller {
            None => out.bool(false),
            Some(c) => {
                out.bool(true);
                // The parameters the controller was built with (the variables may be
                // restored separately, but the controller must not depend on that).
                fmi2_slave::state_record::save(out, c.params());
                out.f64s(&c.observer_state());
                if let Some(a) = c.assist_state() {
                    a.save(out);
                }
            }
        }
    }

    fn restore_state(&mut self, input: &mut StateReader<'_>) -> Result<(), StateError> {
        self.premise_warned = input.bool()?;
        self.step_warned = input.bool()?;
        self.saturation_warned = input.bool()?;
        self.max_certified_step = MAX_CERTIFIED_STEP_FIELD.check(input.f64()?, None)?;
        self.controller = if input.bool()? {
            let params: ControllerParams = fmi2_slave::state_record::restore(input)
                .map_err(|e| StateError(format!("controller parameters: {e}")))?;
            let mut c = Controller::new(params)
                .map_err(|e| StateError(format!("controller parameters: {e}")))?;
            let x = input.f64_array::<5>()?;
            for (field, &v) in OBSERVER_FIELDS.iter().zip(&x) {
                field.check(v, None)?;
            }
            c.set_observer_state(x);
            if c.params().assist.is_some() {
                c.set_assist_state(AssistState::restore(input)?);
            }
            Some(c)
        } else {
            None
        };
        Ok(())
    }
}

/// The saved `max_certified_step` (0 when nothing is certified).
const MAX_CERTIFIED_STEP_FIELD: Field = Field::new("max_certified_step", 0.0, f64::INFINITY);

/// The saved observer estimate `(th, th', tau_h, tau_h', tau_h'')`, in record order, with
/// generous physical bounds (an elbow angle within 1000 rad as the reference check of
/// `law` uses, 1e4 rad/s, 1e6 N.m and its derivatives 1e9 N.m/s, 1e12 N.m/s^2): a
/// restored estimate outside is corrupt, and refused naming the entry.
pub const OBSERVER_FIELDS: [Field; 5] = [
    Field::new("observer theta_hat", -1e3, 1e3),
    Field::new("observer theta_dot_hat", -1e4, 1e4),
    Field::new("observer tau_human_hat", -1e6, 1e6),
    Field::new("observer tau_human_hat'", -1e9, 1e9),
    Field::new("observer tau_human_hat''", -1e12, 1e12),
];

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2_slave::{Logger, Variables};

    #[test]
    fn table_obeys_the_standard_and_names_gains_structurally() {
        let table = ControllerVars::table();
        assert_eq!(table.check(), Ok(()));
        for name in [
            "F0[1]", "F0[2]", "F1[1]", "F1[2]", "L0[1,1]", "L0[5,2]", "L1[3,2]",
        ] {
            let v = table.by_name(name).unwrap();
            assert_eq!(v.causality, fmi2_slave::Causality::CalculatedParameter);
            let user = name.replacen('[', "_user[", 1);
            let u = table
                .by_name(&user)
                .unwrap_or_else(|| panic!("{user} missing"));
            assert_eq!(u.causality, fmi2_slave::Causality::Parameter);
            assert_eq!(
                u.get(&ControllerVars::default()),
                fmi2_slave::Value::Real(0.0)
            );
        }
        for name in [
            "controller_decay_certified",
            "observer_decay_certified",
            "max_certified_step",
        ] {
            let v = table.by_name(name).unwrap();
            assert_eq!(v.causality, fmi2_slave::Causality::CalculatedParameter);
        }
    }

    #[test]
    fn start_values_ask_for_a_synthesis_for_the_paper_scenario() {
        let v = ControllerVars::default();
        assert!(v.synthesize_gains);
        // The design defaults are the lmi crate's (paper patient, 30 and 15 1/s).
        let d = elbow_lmi::elbow::ElbowDesign::default();
        assert_eq!(v.design_request().elbow(), d);
        assert_eq!(v.observer_decay_rate, 15.0);
        // The paper's gains are not a default anywhere.
        assert_eq!(
            v.user_gains(),
            Gains::from_arrays([[0.0; 2]; 2], [[[0.0; 2]; 5]; 2])
        );
        assert_ne!(v.gains_in_use(), Gains::published());
        let p = v.params();
        assert_eq!(p.model.mass, 1.53);
        assert_eq!(p.bounds.z_min, -0.217);
        assert!(!p.reference_from_inputs);
    }

    fn paper_user_gains(v: &mut ControllerVars) {
        let g = Gains::published();
        v.synthesize_gains = false;
        [v.f0_user_1, v.f0_user_2] = g.f[0];
        [v.f1_user_1, v.f1_user_2] = g.f[1];
        v.l0_user = crate::gains::PUBLISHED_L[0];
        v.l1_user = crate::gains::PUBLISHED_L[1];
    }

    #[test]
    fn exit_initialization_synthesizes_certified_gains() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars::default();
        let m = init(&mut vars, &logger);
        let direct = vars.design_request().synthesize().unwrap();
        assert_eq!(vars.gains_in_use(), direct.gains);
        assert!(vars.controller_decay_certified >= 30.0 * 0.999);
        assert!(vars.observer_decay_certified >= 15.0 * 0.999);
        assert!(vars.max_certified_step > 1e-3);
        assert_eq!(m.max_certified_step, vars.max_certified_step);
        assert!(m.pending.is_none());
        assert_eq!(m.controller.unwrap().params().gains, direct.gains);
    }

    #[test]
    fn initialization_mode_gets_see_the_gains_and_exit_reuses_them() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars::default();
        let mut m = ControllerFmu::new(&vars);
        let ctx = Context::new(0.0, Mode::Initialization, &logger);
        m.calculate_values(&mut vars, &ctx).unwrap();
        let seen = vars.gains_in_use();
        assert_ne!(seen.f, [[0.0; 2]; 2]);
        let first = m.pending.clone().unwrap();
        // Another get with nothing changed reuses the design (same elapsed time).
        m.calculate_values(&mut vars, &ctx).unwrap();
        assert_eq!(m.pending.as_ref().unwrap(), &first);
        // A changed design parameter redesigns.
        vars.observer_decay_rate = 20.0;
        m.calculate_values(&mut vars, &ctx).unwrap();
        assert!(vars.observer_decay_certified >= 20.0 * 0.999);
        assert_ne!(vars.gains_in_use(), seen);
        m.exit_initialization(&mut vars, &ctx).unwrap();
        assert!(vars.observer_decay_certified >= 20.0 * 0.999);
    }

    #[test]
    fn infeasible_design_fails_exit_initialization_with_the_solvers_message() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            observer_decay_rate: 1e5,
            ..Default::default()
        };
        let mut m = ControllerFmu::new(&vars);
        let ctx = Context::new(0.0, Mode::Initialization, &logger);
        let err = m.exit_initialization(&mut vars, &ctx).unwrap_err();
        assert_eq!(err.severity, fmi2_slave::Severity::Error);
        assert!(err.message.contains("100000"), "{}", err.message);
        assert!(
            err.message.contains("largest feasible decay rate"),
            "{}",
            err.message
        );
        assert!(m.controller.is_none());
    }

    #[test]
    fn the_papers_gains_set_by_the_user_are_used_and_certified() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars::default();
        paper_user_gains(&mut vars);
        let m = init(&mut vars, &logger);
        assert_eq!(vars.gains_in_use(), Gains::published());
        assert_eq!(m.controller.unwrap().params().gains, Gains::published());
        assert!(vars.controller_decay_certified > 30.0);
        assert!(vars.observer_decay_certified >= 15.0 * 0.99);
        assert!(vars.max_certified_step > 1e-3);
    }

    #[test]
    fn a_step_beyond_the_certified_one_is_warned_once() {
        let logger = Logger::silent("test");
        // Default design: certified up to about 25 ms.
        let mut vars = ControllerVars::default();
        let mut m = init(&mut vars, &logger);
        let h_max = vars.max_certified_step;
        let ctx = Context::new(0.0, Mode::Step, &logger);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        assert!(!m.step_warned);
        let ctx = Context::new(1e-3, Mode::Step, &logger);
        m.do_step(&mut vars, &ctx, h_max * 1.2).unwrap();
        assert!(m.step_warned);
        // Wide premise bounds: certified below 1 ms only, warned at the first 1 ms step.
        let mut vars = ControllerVars {
            z_min: -1e5,
            z_max: 1e5,
            ..Default::default()
        };
        let mut m = init(&mut vars, &logger);
        assert!(
            vars.max_certified_step < 1e-3,
            "{}",
            vars.max_certified_step
        );
        let ctx = Context::new(0.0, Mode::Step, &logger);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        assert!(m.step_warned);
    }

    fn init(vars: &mut ControllerVars, logger: &Logger) -> ControllerFmu {
        let mut m = ControllerFmu::new(vars);
        let ctx = Context::new(0.0, Mode::Initialization, logger);
        m.exit_initialization(vars, &ctx).unwrap();
        m
    }

    #[test]
    fn the_angle_only_observer_never_reads_the_velocity_input() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            observer_output: 2,
            theta: 0.15,
            ..Default::default()
        };
        let mut m = init(&mut vars, &logger);
        // Gains: the velocity column is zero, the certificates hold.
        for l in [&vars.l0, &vars.l1] {
            assert!(l.iter().all(|row| row[1] == 0.0), "{l:?}");
            assert!(l.iter().any(|row| row[0] != 0.0), "{l:?}");
        }
        assert!(vars.observer_decay_certified >= 15.0 * 0.999);
        assert!(vars.controller_decay_certified >= 30.0 * 0.999);
        assert!(vars.max_certified_step > 1e-3);
        // Two copies stepped with the same angles and different velocity inputs give
        // the same outputs, bit for bit.
        let mut other_vars = vars.clone();
        let mut other = m.clone();
        for k in 0..500 {
            let t = k as f64 * 1e-3;
            let ctx = Context::new(t, Mode::Step, &logger);
            let theta = 0.15 + 0.3 * (2.0 * t).sin();
            (vars.theta, vars.theta_dot) = (theta, 0.0);
            (other_vars.theta, other_vars.theta_dot) = (theta, 1e3 * (k as f64).cos());
            m.calculate_values(&mut vars, &ctx).unwrap();
            other.calculate_values(&mut other_vars, &ctx).unwrap();
            assert_eq!(
                vars.tau_robot.to_bits(),
                other_vars.tau_robot.to_bits(),
                "t = {t}"
            );
            assert_eq!(
                vars.tau_human_hat.to_bits(),
                other_vars.tau_human_hat.to_bits()
            );
            m.do_step(&mut vars, &ctx, 1e-3).unwrap();
            other.do_step(&mut other_vars, &ctx, 1e-3).unwrap();
        }
        // With angle and velocity measured, the velocity input matters.
        let mut both = ControllerVars {
            theta: 0.15,
            ..Default::default()
        };
        let mut mb = init(&mut both, &logger);
        let ctx = Context::new(0.0, Mode::Step, &logger);
        mb.calculate_values(&mut both, &ctx).unwrap();
        let at_rest = both.tau_robot;
        both.theta_dot = 1.0;
        mb.calculate_values(&mut both, &ctx).unwrap();
        assert_ne!(at_rest, both.tau_robot);
    }

    #[test]
    fn observer_output_is_checked_and_its_limits_named() {
        let logger = Logger::silent("test");
        for (vars, needle) in [
            (
                ControllerVars {
                    observer_output: 3,
                    ..Default::default()
                },
                "observer_output must be 1 (angle and velocity) or 2 (angle only), got 3",
            ),
            (
                ControllerVars {
                    observer_output: 2,
                    synthesize_gains: false,
                    ..Default::default()
                },
                "not available with synthesize_gains = false",
            ),
            (
                ControllerVars {
                    observer_output: 2,
                    assistance_mode: 1,
                    ..Default::default()
                },
                "not available with assistance_mode = 1",
            ),
            (
                ControllerVars {
                    observer_output: 2,
                    tau_max: 50.0,
                    ..Default::default()
                },
                "not available with the robust design",
            ),
        ] {
            let mut vars = vars;
            let mut m = ControllerFmu::new(&vars);
            let ctx = Context::new(0.0, Mode::Initialization, &logger);
            let e = m.exit_initialization(&mut vars, &ctx).unwrap_err();
            assert!(e.message.contains(needle), "{}", e.message);
        }
    }

    #[test]
    fn hooks_compute_outputs_and_step() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            theta: 0.1,
            ..Default::default()
        };
        let mut m = init(&mut vars, &logger);
        let ctx = Context::new(0.0, Mode::Step, &logger);
        m.calculate_values(&mut vars, &ctx).unwrap();
        let mut direct = Controller::new(vars.params()).unwrap();
        assert_eq!(
            vars.tau_robot,
            direct.outputs(0.0, &vars.inputs()).tau_robot
        );
        assert!((vars.theta_d - (1.5 - 1.57)).abs() < 1e-12);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        direct.step(0.0, 1e-3, &vars.inputs()).unwrap();
        let ctx = Context::new(1e-3, Mode::Step, &logger);
        m.calculate_values(&mut vars, &ctx).unwrap();
        let expected = direct.outputs(1e-3, &vars.inputs());
        assert_eq!(vars.theta_hat, expected.theta_hat);
        assert_eq!(vars.tau_human_hat, expected.tau_human_hat);
        assert_ne!(vars.theta_hat, 0.0, "the observer did not move");
    }

    #[test]
    fn bad_parameter_is_refused_at_exit_initialization() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            l: -0.2,
            ..Default::default()
        };
        let mut m = ControllerFmu::new(&vars);
        let ctx = Context::new(0.0, Mode::Initialization, &logger);
        let err = m.exit_initialization(&mut vars, &ctx).unwrap_err();
        assert!(err.message.contains("l must be"), "{}", err.message);
    }

    #[test]
    fn saved_state_restores_the_observer_and_parameters() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            theta: 0.3,
            ..Default::default()
        };
        paper_user_gains(&mut vars);
        vars.f1_user_1 = -401.0;
        let mut m = init(&mut vars, &logger);
        assert_eq!(vars.f1_1, -401.0);
        let ctx = Context::new(0.0, Mode::Step, &logger);
        for _ in 0..10 {
            m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        }
        let mut w = StateWriter::new();
        m.save_state(&mut w);
        let bytes = w.into_bytes();
        let mut restored = ControllerFmu::new(&ControllerVars::default());
        let mut r = StateReader::new(&bytes);
        restored.restore_state(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(restored, m);
        // Truncated data is an error, not a panic.
        let mut r = StateReader::new(&bytes[..bytes.len() - 3]);
        assert!(ControllerFmu::new(&vars).restore_state(&mut r).is_err());
    }

    #[test]
    fn declared_input_dependencies_cover_the_observed_ones() {
        // Perturb each input at a communication point and see which outputs move; each
        // move must be declared in ModelStructure (depends_on), and the estimates must
        // not move at all (no direct feedthrough).
        let logger = Logger::silent("test");
        let base = ControllerVars {
            theta: 0.2,
            theta_dot: -0.1,
            reference_from_inputs: true,
            theta_d_in: 0.5,
            ..Default::default()
        };
        let mut vars = base.clone();
        let mut m = init(&mut vars, &logger);
        let ctx = Context::new(0.0, Mode::Step, &logger);
        let outputs = |v: &mut ControllerVars, m: &mut ControllerFmu| {
            m.calculate_values(v, &ctx).unwrap();
            [
                ("tau_robot", v.tau_robot),
                ("tau_human_hat", v.tau_human_hat),
                ("theta_d", v.theta_d),
                ("theta_hat", v.theta_hat),
                ("theta_dot_hat", v.theta_dot_hat),
            ]
        };
        let reference = outputs(&mut vars, &mut m);
        let table = ControllerVars::table();
        for input in table
            .variables()
            .iter()
            .filter(|v| v.causality == fmi2_slave::Causality::Input)
        {
            let mut v = base.clone();
            let old = match input.get(&v) {
                fmi2_slave::Value::Real(x) => x,
                other => panic!("{other:?}"),
            };
            assert!(input.set(&mut v, fmi2_slave::Value::Real(old + 0.01)));
            for ((name, before), (_, after)) in reference.iter().zip(outputs(&mut v, &mut m)) {
                if after != *before {
                    let output = table.by_name(name).unwrap();
                    assert!(
                        output.depends_on_variable(input) == Some(true),
                        "{name} depends on {} but does not declare it",
                        input.name
                    );
                }
            }
        }
    }

    #[test]
    fn assist_as_needed_synthesizes_over_the_levels_and_its_state_round_trips() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            assistance_mode: 1,
            theta: 0.5,
            ..Default::default()
        };
        let mut m = init(&mut vars, &logger);
        assert!(vars.controller_decay_certified >= 30.0 * 0.999);
        assert_ne!(
            vars.f_lambda_min,
            [[vars.f0_1, vars.f0_2], [vars.f1_1, vars.f1_2]]
        );
        assert!(
            vars.max_certified_step > 1e-3,
            "{}",
            vars.max_certified_step
        );
        // Run past the first cycle (2 pi s at reference_omega = 1): the level adapts.
        let ctx = Context::new(0.0, Mode::Step, &logger);
        let h = 1e-2;
        for k in 0..700 {
            let ctx = Context::new(k as f64 * h, Mode::Step, &logger);
            m.calculate_values(&mut vars, &ctx).unwrap();
            vars.theta = vars.theta_d - 0.3; // outside the band
            m.do_step(&mut vars, &ctx, h).unwrap();
        }
        m.calculate_values(&mut vars, &Context::new(7.0, Mode::Step, &logger))
            .unwrap();
        assert_eq!(
            vars.assistance_level, 1.0,
            "error outside the band: full help"
        );
        assert!(vars.band_time_fraction == 0.0 && vars.cycle_tracking_rms > 0.29);
        let mut w = StateWriter::new();
        m.save_state(&mut w);
        let bytes = w.into_bytes();
        let mut restored = ControllerFmu::new(&ControllerVars::default());
        let mut r = StateReader::new(&bytes);
        restored.restore_state(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(restored, m);
        let _ = ctx;
        // A level, or a scale, of 2 is refused naming the entry.
        let assist = m.controller.as_ref().unwrap().assist_state().unwrap();
        let at = bytes
            .windows(8)
            .rposition(|b| b == assist.lambda.to_le_bytes())
            .unwrap();
        let mut bad = bytes.clone();
        bad[at..at + 8].copy_from_slice(&2.0f64.to_le_bytes());
        let e = ControllerFmu::new(&vars)
            .restore_state(&mut StateReader::new(&bad))
            .unwrap_err();
        assert!(
            e.0.contains("assist ") && e.0.contains("outside its range"),
            "{}",
            e.0
        );
    }

    #[test]
    fn bad_assistance_switches_are_refused_by_name() {
        let logger = Logger::silent("test");
        for (vars, name) in [
            (
                ControllerVars {
                    assistance_mode: 2,
                    ..Default::default()
                },
                "assistance_mode",
            ),
            (
                ControllerVars {
                    assistance_mode: 1,
                    assistance_source: 5,
                    ..Default::default()
                },
                "assistance_source",
            ),
            (
                ControllerVars {
                    assistance_mode: 1,
                    lambda_min: 0.0,
                    ..Default::default()
                },
                "lambda_min",
            ),
        ] {
            let mut vars = vars;
            let mut m = ControllerFmu::new(&vars);
            let ctx = Context::new(0.0, Mode::Initialization, &logger);
            let err = m.exit_initialization(&mut vars, &ctx).unwrap_err();
            assert!(err.message.contains(name), "{}", err.message);
        }
    }

    #[test]
    fn mode_zero_is_the_papers_law_bit_for_bit() {
        // The same default variables with and without the mode set explicitly to 0 give
        // the same torque as the law computed directly.
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            theta: 0.3,
            theta_dot: 0.1,
            ..Default::default()
        };
        let mut m = init(&mut vars, &logger);
        let ctx = Context::new(0.25, Mode::Step, &logger);
        m.calculate_values(&mut vars, &ctx).unwrap();
        let p = vars.params();
        assert!(p.assist.is_none());
        let law = crate::law::ControlLaw {
            model: p.model,
            bounds: p.bounds,
            f: p.gains.f,
        };
        let direct = law.torque(&p.reference.at(0.25), 0.3, 0.1, 0.0);
        assert_eq!(vars.tau_robot.to_bits(), direct.tau_robot.to_bits());
        assert_eq!(vars.assistance_level, 1.0);
    }

    fn plus_minus_30_percent(v: &mut ControllerVars) {
        let r = elbow_lmi::robust::ParameterRanges::around(v.m, v.l, 0.3);
        (v.m_min, v.m_max, v.l_min, v.l_max) = (r.m_min, r.m_max, r.l_min, r.l_max);
    }

    #[test]
    fn default_ranges_are_the_nominal_design_to_the_bit() {
        let logger = Logger::silent("test");
        let nominal = DesignRequest::synthesize(&ControllerVars::default().design_request())
            .unwrap()
            .gains;
        let bits = |g: &Gains| {
            let mut b: Vec<u64> = g.f.iter().flatten().map(|x| x.to_bits()).collect();
            b.extend(g.l.iter().flat_map(|l| l.iter().map(|x| x.to_bits())));
            b
        };
        // the defaults (0: the point value) and the point values written out
        let mut explicit = ControllerVars::default();
        (explicit.m_min, explicit.m_max) = (explicit.m, explicit.m);
        (explicit.l_min, explicit.l_max) = (explicit.l, explicit.l);
        for mut vars in [ControllerVars::default(), explicit] {
            assert!(!vars.is_robust());
            let mut m = init(&mut vars, &logger);
            assert_eq!(bits(&vars.gains_in_use()), bits(&nominal));
            assert_eq!(vars.gamma_certified, 0.0);
            // every output of a closed loop equals the nominal controller's, to the bit
            let mut direct = Controller::new(ControllerParams {
                gains: nominal,
                ..vars.params()
            })
            .unwrap();
            let (mut th, mut w) = (0.1_f64, 0.0_f64);
            for k in 0..2000 {
                let t = k as f64 * 1e-3;
                let ctx = Context::new(t, Mode::Step, &logger);
                (vars.theta, vars.theta_dot) = (th, w);
                m.calculate_values(&mut vars, &ctx).unwrap();
                let d = direct.outputs(t, &vars.inputs());
                for (a, b) in [
                    (vars.tau_robot, d.tau_robot),
                    (vars.tau_human_hat, d.tau_human_hat),
                    (vars.theta_hat, d.theta_hat),
                    (vars.theta_dot_hat, d.theta_dot_hat),
                    (vars.theta_d, d.theta_d),
                ] {
                    assert_eq!(a.to_bits(), b.to_bits(), "t = {t}");
                }
                let acc = (vars.tau_robot + 1.0 - 2.727 * th.sin()) / 0.0706;
                m.do_step(&mut vars, &ctx, 1e-3).unwrap();
                direct.step(t, 1e-3, &vars.inputs()).unwrap();
                (th, w) = (th + 1e-3 * w, w + 1e-3 * acc);
            }
        }
        // the robust path with point ranges is another design: the test can tell them apart
        let mut bounded = ControllerVars {
            hinf_gamma: 1e-3,
            ..Default::default()
        };
        assert!(bounded.is_robust());
        init(&mut bounded, &logger);
        assert_ne!(bits(&bounded.gains_in_use()), bits(&nominal));
        assert!(bounded.gamma_certified > 0.0 && bounded.gamma_certified <= 1e-3 * (1.0 + 1e-6));
    }

    #[test]
    fn a_plus_minus_30_percent_design_certifies_over_the_range() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars::default();
        plus_minus_30_percent(&mut vars);
        let nominal = vars.design_request().synthesize().unwrap().gains;
        init(&mut vars, &logger);
        let robust = vars.gains_in_use();
        assert_ne!(robust.f, nominal.f);
        assert_eq!(robust.l, nominal.l, "the observer is the nominal one");
        assert!(vars.controller_decay_certified >= 30.0 * (1.0 - 1e-6));
        // lmi's checker, with its own Lyapunov matrices, over the 4 corners x 3 pairs
        let model =
            elbow_lmi::robust::elbow_model(&vars.design_request().elbow(), &vars.ranges()).unwrap();
        assert_eq!(model.vertices.len(), 4);
        let f = |g: &Gains| -> Vec<nalgebra::DMatrix<f64>> {
            g.f.iter()
                .map(|r| nalgebra::DMatrix::from_row_slice(1, 2, r))
                .collect()
        };
        let cert = lmi::robust::certify_robust(&model, &f(&robust), None);
        let decay = cert.decay.unwrap().decay;
        assert!(decay >= 30.0 * 0.999, "{decay}");
        let (gamma, _) = cert.gamma.unwrap();
        assert!(vars.gamma_certified > 0.0);
        assert!(
            gamma <= vars.gamma_certified * (1.0 + 1e-6),
            "checker {gamma} vs design {}",
            vars.gamma_certified
        );
        // the nominal gains do not certify 30 1/s over the same range
        let nominal_decay = lmi::robust::certify_robust(&model, &f(&nominal), None)
            .decay
            .unwrap()
            .decay;
        eprintln!(
            "+-30 %: decay certified over the range: robust {decay:.3} 1/s, nominal \
             {nominal_decay:.3} 1/s; L2 gain robust {:.4e} (checker {gamma:.4e}); F \
             robust {:?}, nominal {:?}",
            vars.gamma_certified, robust.f, nominal.f
        );
        assert!(nominal_decay < 30.0 * 0.99, "{nominal_decay}");
    }

    #[test]
    fn tau_max_bounds_the_design_saturates_and_warns_once() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars {
            tau_max: 60.0,
            ..Default::default()
        };
        plus_minus_30_percent(&mut vars);
        let request = vars.robust_request().unwrap();
        let ff = crate::design::feedforward_peak(&vars.params().model, &vars.params().reference);
        assert_eq!(request.feedback_max, Some(60.0 - ff));
        let direct = vars.design_request().synthesize_robust(&request).unwrap();
        eprintln!(
            "tau_max 60 N.m, +-30 %: feedback bound {:.4} N.m, min gamma {:.4e}, box scale \
             {:.4}, decay {:.3} 1/s, F {:?}, synthesis {:.1} ms",
            request.feedback_max.unwrap(),
            direct.gamma.unwrap(),
            direct.region.as_ref().unwrap().box_scale,
            direct.controller_decay,
            direct.gains.f,
            direct.elapsed.as_secs_f64() * 1e3
        );
        let mut m = init(&mut vars, &logger);
        assert_eq!(vars.gains_in_use(), direct.gains);
        let region = direct.region.clone().unwrap();
        assert!(region.box_scale >= 1.0 - 1e-6, "{region:?}");
        // lmi's checker confirms the region for these gains
        let model =
            elbow_lmi::robust::elbow_model(&vars.design_request().elbow(), &vars.ranges()).unwrap();
        let f: Vec<_> = vars
            .gains_in_use()
            .f
            .iter()
            .map(|r| nalgebra::DMatrix::from_row_slice(1, 2, r))
            .collect();
        let checked =
            lmi::robust::certify_region(&model, &f, &request.input_bound().unwrap()).unwrap();
        assert!(checked.box_scale >= 1.0 - 1e-6, "{checked:?}");
        // the minimised gamma (hinf_gamma = 0 with an input bound)
        assert!(vars.gamma_certified > 0.0);
        // a large error: the law asks for more than tau_max, the torque is held at it
        let ctx = Context::new(0.0, Mode::Step, &logger);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        assert!(!m.saturation_warned);
        vars.theta = 1.0;
        let ctx = Context::new(1e-3, Mode::Step, &logger);
        m.calculate_values(&mut vars, &ctx).unwrap();
        assert_eq!(vars.tau_robot.abs(), 60.0);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        assert!(m.saturation_warned);
        // the flag travels with the FMU state
        let mut w = StateWriter::new();
        m.save_state(&mut w);
        let bytes = w.into_bytes();
        let mut restored = ControllerFmu::new(&ControllerVars::default());
        restored
            .restore_state(&mut StateReader::new(&bytes))
            .unwrap();
        assert_eq!(restored, m);
        assert_eq!(restored.controller.unwrap().params().tau_max, 60.0);
    }

    #[test]
    fn infeasible_robust_requests_fail_naming_what_cannot_be_met() {
        let logger = Logger::silent("test");
        let fail = |vars: ControllerVars| {
            let mut vars = vars;
            let mut m = ControllerFmu::new(&vars);
            let ctx = Context::new(0.0, Mode::Initialization, &logger);
            let err = m.exit_initialization(&mut vars, &ctx).unwrap_err();
            assert_eq!(err.severity, fmi2_slave::Severity::Error);
            assert!(m.controller.is_none());
            eprintln!("{}", err.message);
            err.message
        };
        // tau_max below the feedforward's peak: nothing left to the feedback
        let e = fail(ControllerVars {
            tau_max: 1.0,
            ..Default::default()
        });
        assert!(e.contains("tau_max = 1 N.m leaves nothing"), "{e}");
        // a box of initial errors too large for tau_max: the bound it needs
        let mut v = ControllerVars {
            tau_max: 20.0,
            initial_error_max: 0.5,
            initial_error_rate_max: 5.0,
            ..Default::default()
        };
        plus_minus_30_percent(&mut v);
        let e = fail(v);
        assert!(e.contains("infeasible") && e.contains("tau_max"), "{e}");
        assert!(e.contains("needs a feedback bound of about"), "{e}");
        // a gamma bound below the smallest certifiable one under the input bound
        let mut v = ControllerVars {
            tau_max: 60.0,
            hinf_gamma: 1e-6,
            ..Default::default()
        };
        plus_minus_30_percent(&mut v);
        let e = fail(v);
        assert!(e.contains("hinf_gamma = 0.000001"), "{e}");
        assert!(e.contains("smallest certifiable L2 gain"), "{e}");
        // bad parameters and combinations, by name
        for (v, name) in [
            (
                ControllerVars {
                    m_min: 2.0,
                    ..Default::default()
                },
                "[m_min, m_max]",
            ),
            (
                ControllerVars {
                    l_max: -0.3,
                    ..Default::default()
                },
                "l_max must be",
            ),
            (
                ControllerVars {
                    tau_max: 50.0,
                    reference_from_inputs: true,
                    ..Default::default()
                },
                "feedforward_reserve",
            ),
            (
                ControllerVars {
                    hinf_gamma: 1e-2,
                    assistance_mode: 1,
                    ..Default::default()
                },
                "assistance_mode = 1",
            ),
            (
                ControllerVars {
                    tau_max: f64::NAN,
                    ..Default::default()
                },
                "tau_max must be",
            ),
        ] {
            let e = fail(v);
            assert!(e.contains(name), "{name}: {e}");
        }
    }

    #[test]
    fn out_of_sector_premise_is_warned_once() {
        let logger = Logger::silent("test");
        let mut vars = ControllerVars::default();
        let mut m = init(&mut vars, &logger);
        let ctx = Context::new(0.0, Mode::Step, &logger);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        assert!(!m.premise_warned);
        // sin(x)/x = -0.21723 at x = 4.4934, below z_min = -0.217.
        vars.theta = 4.4934;
        let ctx = Context::new(1e-3, Mode::Step, &logger);
        m.do_step(&mut vars, &ctx, 1e-3).unwrap();
        assert!(m.premise_warned);
    }
}
