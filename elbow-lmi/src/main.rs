//! `lmi`: LMI synthesis and certificates from the command line.
//!
//! ```text
//! lmi design PROBLEM.(toml|json)   gains as JSON on stdout; eigenvalues and certified
//!                                  decay rates on stderr
//! lmi check GAINS.(toml|json)      certificate(s) as JSON on stdout; exit code 1 if a
//!                                  design cannot be certified
//! ```
//!
//! File formats: see `elbow_lmi::problem`; examples in `elbow-lmi/examples/`.

use std::process::ExitCode;

use elbow_lmi::problem::{parse, run_check, run_design, CheckFile, DesignFile};

fn usage() -> ExitCode {
    eprintln!("usage: lmi design PROBLEM.(toml|json) | lmi check GAINS.(toml|json)");
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        return usage();
    }
    let (cmd, path) = (args[1].as_str(), args[2].as_str());
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("lmi: cannot read {path}: {e}");
            return ExitCode::from(2);
        }
    };
    match cmd {
        "design" => {
            let out = parse::<DesignFile>(path, &text).and_then(|f| run_design(&f));
            match out {
                Ok(o) => {
                    for (label, eig) in &o.eigenvalues {
                        let s: Vec<String> = eig
                            .iter()
                            .map(|[re, im]| format!("{re:.4}{im:+.4}i"))
                            .collect();
                        eprintln!("eigenvalues of {label}: {}", s.join(", "));
                    }
                    if let Some(d) = o.controller_decay {
                        eprintln!("certified controller decay rate: {d:.4} rad/s");
                    }
                    if let Some(d) = o.observer_decay {
                        eprintln!("certified observer decay rate: {d:.4} rad/s");
                    }
                    if let Some(d) = o.loop_decay {
                        eprintln!("certified decay rate of the coupled loop: {d:.4} rad/s");
                    }
                    if let Some(g) = o.gamma {
                        eprintln!("certified L2 gain (disturbance torque to angle error): {g:.6e} rad/(N m)");
                    }
                    if let Some(r) = &o.region {
                        eprintln!(
                            "|u| <= {} N m certified on x^T P x <= {:.6e}, which contains the box {:?} scaled by {:.4}",
                            r.u_max, r.level, r.initial_errors, r.box_scale
                        );
                    }
                    if let Some(h) = o.max_certified_step {
                        eprintln!("largest stable communication step: {:.3} ms", h * 1e3);
                    }
                    match serde_json::to_string_pretty(&o) {
                        Ok(j) => println!("{j}"),
                        Err(e) => {
                            eprintln!("lmi: {e}");
                            return ExitCode::FAILURE;
                        }
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("lmi: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        "check" => {
            let file = match parse::<CheckFile>(path, &text) {
                Ok(f) => f,
                Err(e) => {
                    eprintln!("lmi: {e}");
                    return ExitCode::FAILURE;
                }
            };
            let mut ok = true;
            let mut outs = Vec::new();
            for (what, r) in run_check(&file) {
                match r {
                    Ok(c) => {
                        eprintln!("{what}: common Lyapunov matrix found, certified decay rate {:.4} rad/s (upper bound {:.4})", c.decay, c.decay_upper_bound);
                        if let Some(g) = c.gamma {
                            eprintln!("{what}: certified L2 gain {g:.6e}");
                        }
                        if let Some(r) = &c.region {
                            eprintln!(
                                "{what}: |u| <= {} certified on x^T P x <= {:.6e}, containing the box {:?} scaled by {:.4}",
                                r.u_max, r.level, r.initial_errors, r.box_scale
                            );
                        }
                        outs.push(serde_json::to_value(&c).unwrap_or_default());
                    }
                    Err(e) => {
                        ok = false;
                        eprintln!("{what}: NOT certified: {e}");
                        outs.push(serde_json::json!({ "what": what, "error": e.to_string() }));
                    }
                }
            }
            match serde_json::to_string_pretty(&outs) {
                Ok(j) => println!("{j}"),
                Err(e) => eprintln!("lmi: {e}"),
            }
            if ok {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            }
        }
        _ => usage(),
    }
}
