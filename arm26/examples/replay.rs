//! Replays inputs through the arm26 plant and writes CSV, for the OpenSim fidelity
//! tests (`tests/python/test_opensim_arm26.py`).
//!
//! ```text
//! replay geometry THETAS.csv OUT.csv
//!     THETAS.csv: one angle (rad) per line; OUT.csv: theta, then l_MT and r per muscle.
//! replay sim INPUTS.csv OUT.csv [--theta0 X] [--pd KP KD]
//!     INPUTS.csv rows: t, tau_robot, u_1..u_6 (file muscle order), one per 1 ms step,
//!     held over [t, t_next). The state starts at theta0 at rest with activations equal
//!     to the first excitations and fibres in equilibrium. With --pd the robot torque
//!     is KP (th_d - th) + KD (th_d' - th') at each step start, th_d the paper's
//!     1.57 sin(t + 1.5 pi) + 1.5. OUT.csv rows (one per communication point):
//!     t, theta, theta_dot, tau_human, tau_robot, then a, l_M, F_T, r, l_MT per muscle.
//! ```

use arm26::{Arm26Model, Inputs, N_MUSCLES};
use std::io::{BufRead, Write};

fn read_rows(path: &str) -> Result<Vec<Vec<f64>>, String> {
    let f = std::fs::File::open(path).map_err(|e| format!("{path}: {e}"))?;
    let mut rows = Vec::new();
    for (n, line) in std::io::BufReader::new(f).lines().enumerate() {
        let line = line.map_err(|e| format!("{path}: {e}"))?;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') || t.starts_with(|c: char| c.is_alphabetic()) {
            continue;
        }
        let row: Result<Vec<f64>, _> = t.split(',').map(|x| x.trim().parse::<f64>()).collect();
        rows.push(row.map_err(|e| format!("{path}:{}: {e}", n + 1))?);
    }
    Ok(rows)
}

fn desired(t: f64) -> (f64, f64) {
    let w = t + 1.5 * std::f64::consts::PI;
    (1.57 * w.sin() + 1.5, 1.57 * w.cos())
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        return Err("usage: replay geometry|sim IN.csv OUT.csv [--theta0 X] [--pd KP KD]".into());
    }
    let model = Arm26Model::default();
    let mut out =
        std::io::BufWriter::new(std::fs::File::create(&args[3]).map_err(|e| e.to_string())?);
    let names = model.muscle_names();
    match args[1].as_str() {
        "geometry" => {
            write!(out, "theta").unwrap();
            for n in names {
                write!(out, ",lmt_{n}").unwrap();
            }
            for n in names {
                write!(out, ",r_{n}").unwrap();
            }
            writeln!(out).unwrap();
            for row in read_rows(&args[2])? {
                let th = row[0];
                let g = model.path_geometry(th);
                write!(out, "{th:.17e}").unwrap();
                for p in &g {
                    write!(out, ",{:.17e}", p.length).unwrap();
                }
                for p in &g {
                    write!(out, ",{:.17e}", p.moment_arm).unwrap();
                }
                writeln!(out).unwrap();
            }
        }
        "sim" => {
            let mut theta0 = 0.0;
            let mut pd: Option<(f64, f64)> = None;
            let mut i = 4;
            while i < args.len() {
                match args[i].as_str() {
                    "--theta0" => {
                        theta0 = args[i + 1].parse().map_err(|e| format!("--theta0: {e}"))?;
                        i += 2;
                    }
                    "--pd" => {
                        pd = Some((
                            args[i + 1].parse().map_err(|e| format!("--pd: {e}"))?,
                            args[i + 2].parse().map_err(|e| format!("--pd: {e}"))?,
                        ));
                        i += 3;
                    }
                    o => return Err(format!("unknown option {o}")),
                }
            }
            let rows = read_rows(&args[2])?;
            if rows.len() < 2 || rows.iter().any(|r| r.len() != 2 + N_MUSCLES) {
                return Err("inputs: need >= 2 rows of t, tau_robot, 6 excitations".into());
            }
            let a0: [f64; N_MUSCLES] = std::array::from_fn(|k| rows[0][2 + k]);
            let mut s = model
                .equilibrate(theta0, 0.0, &a0)
                .map_err(|e| e.to_string())?;
            s.time = rows[0][0];
            write!(out, "t,theta,theta_dot,tau_human,tau_robot").unwrap();
            for q in ["a", "lm", "ft", "r", "lmt"] {
                for n in names {
                    write!(out, ",{q}_{n}").unwrap();
                }
            }
            writeln!(out).unwrap();
            let write_row = |out: &mut std::io::BufWriter<std::fs::File>,
                             t: f64,
                             o: &arm26::Outputs,
                             tr: f64| {
                write!(
                    out,
                    "{t:.10},{:.17e},{:.17e},{:.17e},{:.17e}",
                    o.theta, o.theta_dot, o.tau_human, tr
                )
                .unwrap();
                for arr in [
                    &o.activation,
                    &o.fiber_length,
                    &o.tendon_force,
                    &o.moment_arm,
                    &o.mt_length,
                ] {
                    for v in arr.iter() {
                        write!(out, ",{v:.17e}").unwrap();
                    }
                }
                writeln!(out).unwrap();
            };
            for k in 0..rows.len() - 1 {
                let (t, t1) = (rows[k][0], rows[k + 1][0]);
                let tau = match pd {
                    Some((kp, kd)) => {
                        let (thd, thd_dot) = desired(t);
                        kp * (thd - s.theta) + kd * (thd_dot - s.theta_dot)
                    }
                    None => rows[k][1],
                };
                let u = Inputs {
                    tau_robot: tau,
                    excitation: std::array::from_fn(|m| rows[k][2 + m]),
                };
                if k == 0 {
                    let o = model.outputs(&s, &u);
                    write_row(&mut out, t, &o, tau);
                }
                let o = model
                    .advance(&mut s, t1 - t, &u)
                    .map_err(|e| e.to_string())?;
                write_row(&mut out, t1, &o, tau);
            }
        }
        m => return Err(format!("unknown mode {m}")),
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("replay: {e}");
        std::process::exit(1);
    }
}
