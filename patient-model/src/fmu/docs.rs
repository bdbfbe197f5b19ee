//! The FMU's documentation (`documentation/index.html`), beside the code it describes.

/// The model's equations and the sources of its defaults, for the FMU's
/// `documentation/index.html`.
pub const EQUATIONS_HTML: &str = r#"<p>The patient's motor control of the elbow: what a human sends to the six arm26 muscles (TRIlong, TRIlat,
TRImed, BIClong, BICshort, BRA) given the movement asked of them (<code>theta_d</code>, <code>theta_d_dot</code>) and
what proprioception and the muscle spindles report (<code>theta</code>, <code>theta_dot</code>,
<code>fiber_length.&lt;m&gt;</code>, <code>fiber_velocity.&lt;m&gt;</code>, to be connected from the arm FMU's outputs of the
same names). Its outputs <code>excitation.&lt;m&gt;</code> drive the arm FMU's inputs of the same names.</p>
<h3>Voluntary control</h3>
<pre>tau_v = E [ I_m theta_d'' + G_m sin(theta_d) + K_p (theta_d - theta)(t - D_fb) + K_d (theta_d' - theta')(t - D_fb) ]
c_m   = |r_m(theta)| F_iso,m f_L(l_M,m / l_o,m) f_V(l_M,m' / ((0.25 + 0.75 a_m) v_max l_o,m))   (what muscle m can give: moment arm x force)
tau_p = sum_m r_m(theta) F_iso,m f_PE(l_M,m / l_o,m)                     (the muscles' passive torque)
C_f, C_e = sums of c_m over flexors (r_m &gt; 0) and extensors (r_m &lt; 0),   tau_cc = cocontraction min(C_f, C_e)
u_v,m = min( (max(+-(tau_v - tau_p), 0) + tau_cc) / C_group,  voluntary_drive (1 - M_F,m) ) (1 + noise xi_m)</pre>
<p>f_L, f_PE and f_V are Thelen's (2003) active and passive force-length and force-velocity curves with arm26's
parameters (f_V solved for the force: Hill's hyperbola (1 + x)/(1 - x/A_f) when shortening,
(1 + x k F_len)/(1 + x k), k = (2 + 2/A_f)/(F_len - 1), when lengthening); a_m is the excitation sent before, theta,
l_M, l_M' the newest sensed values.</p>
<p>An internal model of the own arm (I_m = <code>model_inertia</code>, G_m = <code>model_gravity_torque</code>: arm26's forearm,
0.0706 kg m^2 and 2.727 N m in reference/arm26.osim) gives the feedforward of the desired motion; theta_d is
extrapolated by one communication step from the last sample, plus <code>feedforward_lead</code> (s, default 0: a
lead that makes up for the muscles' activation lag, chosen per subject, not measured), theta_d'' is the difference of
the last two samples of theta_d_dot. Feedback of the angle and velocity errors as sensed <code>feedback_delay</code> earlier (default 0.1 s:
transcortical / proprioceptive feedback delays of about 100 ms, Franklin and Wolpert 2011, Neuron 72:425), with gains
<code>feedback_stiffness</code>, <code>feedback_damping</code> (defaults chosen for a stable loop with that delay on
arm26's forearm: the largest gains found stable in the closed loop with arm26 at 1 ms, K_p = 3 N m/rad, K_d = 0.5 N m s/rad; K_p = 5 oscillates).
r_m, F_iso, l_o, gamma are arm26's (the patient's internal model of its muscles is built from the same
<code>.osim</code> file; it does not know of <code>strength.&lt;m&gt;</code> or <code>hand_load_mass</code> set in the arm:
the feedback absorbs what it misses). Every muscle of a group gets the same excitation, so each contributes in
proportion to its capacity; the co-contraction adds equal and opposite torques (default <code>cocontraction</code> 0:
no co-contraction, a value to set per subject). <code>voluntary_drive</code> in [0, 1] caps the voluntary excitation
(weakness: 0 is a relaxed or paralysed arm).</p>
<h3>Stretch reflex (Feldman's lambda model)</h3>
<pre>p_m = (l_M,m / l_o,m - l_min,m) / (l_max,m - l_min,m),   p_m' = (l_M,m' / l_o,m) / (l_max,m - l_min,m)   (sensed reflex_delay earlier)
u_r,m = min(1, k [p_m + mu p_m' - rho]^+),   rho = rho_h + s (rho_s - rho_h),   k = k_h + s (k_s - k_h)</pre>
<p>s = <code>spasticity</code> in [0, 1] (default 0, healthy) moves the threshold and gain from the healthy values to
the spastic ones.</p>
<p>The form is Feldman's lambda model (Feldman 1986, J Mot Behav 18:17), whose dynamic threshold lambda* = lambda - mu v
falls with the stretch velocity; in spasticity the tonic stretch reflex threshold moves inside the joint's range
(Levin and Feldman 1994, Brain Res 657:23; Calota, Feldman, Levin 2008, Clin Neurophysiol 119:2329), while in healthy
subjects at rest it lies beyond it. l_min, l_max bound each fibre's length over the elbow's nominal range
(0..2.269 rad, rigid tendon at slack length), so p is the stretch as a fraction of the muscle's range.
<code>reflex_delay</code> default 0.025 s: the short-latency (spinal, M1) stretch response of the elbow muscles,
20-30 ms (Matthews 1991, Trends Neurosci 14:87). The thresholds and gains are chosen, not measured: rho_h =
<code>reflex_threshold</code> 1.5 (beyond the range with room for mu p' at 4 rad/s, so a healthy subject shows no
reflex in the stretch test), rho_s = <code>spastic_threshold</code> 0.4 (a catch within the range),
k_h = <code>reflex_gain</code> 1, k_s = <code>spastic_gain</code> 4, mu = <code>reflex_velocity_gain</code> 0.1 s.
The excitation sent is min(1, u_v + u_r).</p>
<h3>Fatigue (Xia and Frey Law 2008, J Biomech 41:3046)</h3>
<pre>M_A' = C - F M_A,   M_R' = -C + R M_F,   M_F' = F M_A - R M_F,   TL = u_v,m
C = L_D (TL - M_A) if M_A &lt; TL and M_R &gt; TL - M_A;  L_D M_R if M_A &lt; TL and M_R &lt;= TL - M_A;  L_R (TL - M_A) if M_A &gt;= TL</pre>
<p>One model per muscle, the target load being its voluntary excitation; the fatigued fraction M_F caps what can
still be recruited (1 - M_F above). L_D = L_R = 10 1/s (Xia and Frey Law 2008). F = <code>fatigue_rate</code>
(default 0: off; the elbow's F = 0.00912 1/s of Frey-Law, Looft, Heitsman 2012, J Biomech 45:1803, for a tiring
subject), R = <code>recovery_rate</code> (default 0.00094 1/s, the elbow's R there). Explicit Euler in substeps of
at most 1 ms.</p>
<h3>Effort adaptation, "slacking" (Emken, Benitez, Sideris, Bobrow, Reinkensmeyer 2007, J Neurophysiol 97:3997)</h3>
<pre>E' = a ( min(1, |theta_d - theta|(t - D_fb) / e_0) - E ),   E(t0) = 1</pre>
<p>Emken et al. model motor adaptation as the error-based update with a forgetting factor u_{i+1} = f u_i + g e_i
(greedy minimization of error and effort); this is its continuous-time form with the forgetting rate a =
<code>slacking_rate</code> ((1 - f) per trial time) and e_0 = <code>slacking_error</code> = (1 - f)/g: the error at
which effort stays full. Under a robot that removes the error, the effort decays (Reinkensmeyer et al. 2009,
"slacking"). Default a = 0 (off); e_0 = 0.05 rad is chosen. Solved exactly over a step with the error held.
<code>effort</code> = E multiplies the voluntary torque.</p>
<h3>Signal-dependent noise (Harris and Wolpert 1998, Nature 394:780)</h3>
<p>The voluntary excitation is multiplied by 1 + <code>noise</code> xi_m, xi_m standard normal, drawn anew at every
communication step (noise whose standard deviation grows with the motor command). Default 0 (off). The generator is
SplitMix64 (Steele, Lea, Flood 2014) seeded by <code>seed</code>, Box-Muller for the normal deviates, so a seed gives
the same run bit for bit on every machine.</p>
<h3>Delays and state</h3>
<p>The sensed signals of every communication point are kept with their times as long as the longer delay needs them.
A delayed value is the stored sample at exactly t - D when there is one (within 1e-9 s), so a delay that is a whole
number of communication steps is exact; otherwise it is interpolated linearly between the two samples around it, and
a delay shorter than the communication step acts as one step. Before the start time the history is the start
sample, in which the patient is at rest in the start posture: the spindles report the fibre lengths of the internal
model at theta (rigid tendons) and no velocity; the inputs at the start time replace it at the first step. The outputs at t + h come from the samples up to t (no direct feedthrough). Everything that evolves (the
history, the fatigue compartments, the effort, the generator and its last draws) is the FMU state:
fmi2GetFMUstate / fmi2SetFMUstate / serialization continue bit for bit.</p>
"#;
