//! The FMU's documentation (`documentation/index.html`), beside the code it describes.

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
