//! The FMU's documentation (`documentation/index.html`), beside the code it describes.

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
saturated torque) and warns once, with the time, when saturation is first reached. The observer is the
nominal model's; by default its gains are LMI (19)'s. Under mismatch the torque estimate couples the observer to
the law (the estimate takes up what the model gets wrong, and the law cancels it), and the separation principle
fails: the paper's design is unstable at the heavy, long corner of +-30 %. With <code>coupled_observer_decay &gt; 0</code>
the observer gains are designed for that loop (<code>lmi::coupled</code>, <code>elbow_lmi::coupled</code>): around rest, in the
coordinates (theta, theta_dot, observer error), with P = diag(P_p, P_o) and W_k = P_o L_k,
He(P A_ik^j) - He([0; W_k C]) + 2 alpha P &lt; 0 at every parameter corner j and Tanaka pair (i, k), so the loop with the
robust F_k decays at that rate at every corner; <code>observer_decay_certified</code> is then the loop's certified rate.
<code>max_certified_step</code> is the nominal model's. An infeasible request fails fmi2ExitInitializationMode with fmi2Error naming
what cannot be met and what can (the largest feasible decay rate, the feedback bound the box needs, or the smallest certifiable
gamma). The robust design needs <code>synthesize_gains = true</code> and <code>assistance_mode = 0</code>. (The descriptor form of Guerra,
Lauber and colleagues is not used: on this plant it certifies the same decay rates and L2 gain as the standard form
above, tests/python/test_descriptor_form.py.)</p>
<p>Outputs at a communication point: tau_robot depends directly on theta, theta_dot (and the reference inputs);
tau_human_hat, theta_hat, theta_dot_hat are the observer estimate.</p>
<p>Largest communication step: 10 s. A longer <code>fmi2DoStep</code> is refused with fmi2Error and a message naming
this maximum (take several smaller steps).</p>
<p>FMU states: <code>fmi2DeSerializeFMUstate</code> checks, besides format, GUID and checksum (which only detects accidents),
that every restored value is finite and within its physical range: every Real variable, the instance times, the observer estimate (|theta_hat| &lt;= 1e3 rad, |theta_dot_hat| &lt;= 1e4 rad/s, |tau_human_hat| &lt;= 1e6 N.m, its derivatives &lt;= 1e9 and 1e12), <code>max_certified_step</code> &gt;= 0 and the controller parameters (checked as at fmi2ExitInitializationMode). A value outside is refused with fmi2Error naming the field.</p>
<p>No NaN or infinity leaves the FMU: <code>fmi2GetReal</code> of a value that is not finite (a model that diverged) answers
fmi2Error naming the variable, and a restored state whose outputs are not finite is refused.</p>
"#;
