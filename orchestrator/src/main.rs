//! `orchestrator`: run FMI 2.0 co-simulation scenarios.
//!
//! It composes the generic `cosim` library with the elbow experiment's stages
//! (`elbow-experiment`): the rigid-pendulum identification is offered to every
//! scenario, and with no argument it runs the paper's experiment
//! (`scenarios/paper.toml`) into `results/paper/`, building the project's FMUs first
//! if needed.

// The doc comments of the commands are clap's `--help` text, where `<out>/cases/<index>/`
// is a path and `[sweep]` a TOML table, not HTML or intra-doc links.
#![allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cosim::info;
use cosim::runner::{self, Options};
use cosim::scenario::Scenario;
use elbow_experiment::identify::{Columns, Nuisance, PendulumSpec, RIGID_PENDULUM};
use elbow_experiment::paper;
use fmi2_host::Fmu;

#[derive(Parser)]
#[command(
    version,
    about = "FMI 2.0 co-simulation master; with no command, runs the paper's experiment"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Cmd>,
    /// Print no progress bar and only warnings from the FMUs.
    #[arg(long, global = true)]
    quiet: bool,
}

/// The flags of `orchestrator sweep`.
#[derive(clap::Args)]
struct SweepArgs {
    /// The sweep file.
    sweep: PathBuf,
    /// Output folder (default results/<sweep file name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only shard I of N (1 <= I <= N): the cases whose index is I-1 modulo N.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    shard: Option<(u64, u64)>,
    /// Join the folders of finished shards into --out (the same table as one
    /// unsharded sweep) instead of running.
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with = "shard")]
    merge: Vec<PathBuf>,
    /// Keep the run CSVs of these cases (comma-separated indices) in
    /// <out>/cases/<index>/.
    #[arg(long, value_name = "INDICES", value_delimiter = ',')]
    keep_csv: Vec<u64>,
    /// After the sweep, run again the K cases with the largest METRIC, keeping
    /// their CSVs in <out>/cases/<index>/.
    #[arg(long, value_name = "K:METRIC", value_parser = parse_worst)]
    keep_worst: Option<(usize, String)>,
    /// Draw no figures.
    #[arg(long)]
    no_figures: bool,
    /// Run each case in a child process of its own: an FMU that crashes, calls
    /// exit() or hangs (see --call-timeout) ends only its case, recorded as failed
    /// with the instance, the FMI call and the time, and the sweep goes on.
    #[arg(long)]
    isolate: bool,
    /// With --isolate: end a case when one FMI call takes longer than this
    /// (seconds), naming the instance and the call.
    #[arg(long, value_name = "SECONDS", value_parser = parse_timeout, requires = "isolate")]
    call_timeout: Option<f64>,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a scenario: CSV per run, summary.json, figures.
    Run {
        /// The scenario file.
        scenario: PathBuf,
        /// Output folder (default results/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// End the run when one FMI call takes longer than this (seconds), naming the
        /// instance and the call; the rows recorded so far are kept (exit status 124).
        #[arg(long, value_name = "SECONDS", value_parser = parse_timeout)]
        call_timeout: Option<f64>,
    },
    /// Run a scenario over many cases (a sweep file: a scenario and its [sweep] axes)
    /// on every core: cases.csv, cases.jsonl, summary and figures. Killed and started
    /// again, it goes on from the cases done (journal.jsonl).
    Sweep(SweepArgs),
    /// One case of a sweep in this process, its record written to record.json in the
    /// case's folder: what `sweep --isolate` runs in each child.
    #[command(hide = true)]
    SweepCase {
        /// The sweep file.
        sweep: PathBuf,
        /// The case index.
        index: u64,
        /// The case's folder (its CSVs and fmu.log).
        dir: PathBuf,
        /// End the case when one FMI call takes longer than this (seconds).
        #[arg(long, value_name = "SECONDS", value_parser = parse_timeout)]
        call_timeout: Option<f64>,
        /// Write the case's CSVs into its folder (a kept case); without, its rows
        /// stay in memory.
        #[arg(long)]
        keep_csv: bool,
    },
    /// Show an FMU's capabilities and variables (or an SSP's components and theirs).
    Info {
        /// An .fmu file, an unpacked folder, or an .ssp archive.
        fmu: PathBuf,
    },
    /// Resolve every name, type, causality and unit of a scenario without running it.
    Check {
        /// The scenario file.
        scenario: PathBuf,
    },
    /// Write one run of a scenario as an SSP 1.0 archive (SystemStructure.ssd, the FMUs,
    /// the parameter values in an .ssv) for other SSP tools.
    ExportSsp {
        /// The scenario file.
        scenario: PathBuf,
        /// The run to export.
        #[arg(long)]
        run: String,
        /// The .ssp file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Fit a joint's inertia and gravity torque (I th'' + G sin th = sum of torques)
    /// to a recorded movement in a CSV (a `time` column and the named ones, sampled
    /// with the torque held between samples); prints the result as JSON.
    Identify {
        /// The CSV file (for example a run's CSV, or a recording from the lab).
        csv: PathBuf,
        /// Column of the joint angle (rad).
        #[arg(long)]
        angle: String,
        /// Column of the joint velocity (rad/s).
        #[arg(long)]
        velocity: String,
        /// Column of a known torque on the joint (N·m); repeat to sum several.
        #[arg(long, required = true)]
        torque: Vec<String>,
        /// Unmodelled torques fitted alongside: viscous, linear_spring (repeatable).
        #[arg(long, value_parser = parse_nuisance)]
        nuisance: Vec<Nuisance>,
        /// Only samples at or after this time (s).
        #[arg(long)]
        after: Option<f64>,
        /// Only samples before this time (s).
        #[arg(long)]
        until: Option<f64>,
        /// Gravity of the target model, for m and l (m/s²).
        #[arg(long, default_value_t = 9.81)]
        gravity: f64,
    },
}

fn parse_nuisance(s: &str) -> std::result::Result<Nuisance, String> {
    match s {
        "viscous" => Ok(Nuisance::Viscous),
        "linear_spring" => Ok(Nuisance::LinearSpring),
        _ => Err(format!("{s:?}: expected viscous or linear_spring")),
    }
}

fn parse_timeout(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 && t < 1e9 => Ok(t),
        _ => Err(format!("{s:?}: expected a positive number of seconds")),
    }
}

fn parse_shard(s: &str) -> std::result::Result<(u64, u64), String> {
    let bad = || format!("{s:?}: expected I/N with 1 <= I <= N, for example 2/8");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (u64, u64) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

fn parse_worst(s: &str) -> std::result::Result<(usize, String), String> {
    let bad = || format!("{s:?}: expected K:METRIC, for example 5:tracking_rms_rad");
    let (k, m) = s.split_once(':').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    if k == 0 || m.trim().is_empty() {
        return Err(bad());
    }
    Ok((k, m.trim().to_owned()))
}

/// Why the program failed.
#[derive(Debug)]
enum Failure {
    /// The co-simulation.
    Cosim(cosim::Error),
    /// Building the FMUs before the paper's run.
    Build(paper::BuildError),
}

impl From<cosim::Error> for Failure {
    fn from(e: cosim::Error) -> Self {
        Failure::Cosim(e)
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Cosim(e) => e.fmt(f),
            Failure::Build(e) => e.fmt(f),
        }
    }
}

fn run_scenario(
    path: &Path,
    out: PathBuf,
    quiet: bool,
    build: bool,
) -> std::result::Result<(), Failure> {
    let scenario = Scenario::load(path)?;
    if build {
        paper::ensure_fmus(&scenario, quiet).map_err(Failure::Build)?;
    }
    let methods = elbow_experiment::methods();
    runner::run_scenario(
        &scenario,
        &Options {
            out,
            quiet,
            methods,
            in_memory: false,
        },
    )?;
    Ok(())
}

/// `orchestrator sweep`: runs the sweep (or its shard), or joins finished shards.
fn run_sweep(args: SweepArgs, quiet: bool) -> cosim::Result<()> {
    let isolate = args
        .isolate
        .then(|| isolation(args.call_timeout))
        .transpose()?;
    let opts = cosim::sweep::Options {
        out: args.out.unwrap_or_else(|| {
            PathBuf::from("results").join(args.sweep.file_stem().unwrap_or_default())
        }),
        jobs: args.jobs.unwrap_or_else(|| {
            std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
        }),
        shard: args.shard,
        keep_csv: args.keep_csv,
        keep_worst: args.keep_worst,
        figures: !args.no_figures,
        quiet,
        methods: elbow_experiment::methods(),
        isolate,
    };
    let sweep = cosim::sweep::Sweep::load(&args.sweep)?;
    if args.merge.is_empty() {
        cosim::sweep::run(&sweep, &opts)?;
    } else {
        cosim::sweep::merge(&sweep, &args.merge, &opts)?;
    }
    Ok(())
}

/// How `sweep --isolate` runs a case: this binary's hidden `sweep-case` command.
fn isolation(call_timeout: Option<f64>) -> cosim::Result<cosim::sweep::isolate::Isolation> {
    let program = std::env::current_exe()
        .map_err(|e| cosim::Error::io("the orchestrator's own executable", e))?;
    let mut args: Vec<std::ffi::OsString> = vec!["--quiet".into(), "sweep-case".into()];
    if let Some(t) = call_timeout {
        args.extend(["--call-timeout".into(), t.to_string().into()]);
    }
    Ok(cosim::sweep::isolate::Isolation { program, args })
}

/// The `identify` command's JSON: the fit with the file it was fitted on.
#[derive(serde::Serialize)]
struct IdentifyOutput<'a> {
    run: String,
    model: &'a str,
    #[serde(flatten)]
    fit: elbow_experiment::identify::Pendulum,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: std::result::Result<(), Failure> = match cli.command {
        None => run_scenario(&paper::paper_scenario(), paper::paper_out(), cli.quiet, true),
        Some(Cmd::Run {
            scenario,
            out,
            call_timeout,
        }) => {
            cosim::guard::set_call_timeout(
                call_timeout.map(std::time::Duration::from_secs_f64),
            );
            let out = out.unwrap_or_else(|| {
                PathBuf::from("results").join(scenario.file_stem().unwrap_or_default())
            });
            run_scenario(&scenario, out, cli.quiet, false)
        }
        Some(Cmd::Sweep(args)) => run_sweep(args, cli.quiet).map_err(Failure::from),
        Some(Cmd::SweepCase {
            sweep,
            index,
            dir,
            call_timeout,
            keep_csv,
        }) => {
            cosim::guard::set_call_timeout(
                call_timeout.map(std::time::Duration::from_secs_f64),
            );
            cosim::sweep::isolate::serve_case(
                &sweep,
                index,
                &dir,
                keep_csv,
                &elbow_experiment::methods(),
            )
            .map_err(Failure::from)
        }
        Some(Cmd::Identify {
            csv,
            angle,
            velocity,
            torque,
            nuisance,
            after,
            until,
            gravity,
        }) => {
            let spec = PendulumSpec {
                angle,
                velocity,
                torque: Columns::Many(torque),
                nuisance,
                after,
                until,
                gravity,
            };
            spec.identify_csv(&csv)
                .map(|fit| {
                    let out = IdentifyOutput {
                        run: csv.display().to_string(),
                        model: RIGID_PENDULUM,
                        fit,
                    };
                    println!(
                        "{}",
                        serde_json::to_string_pretty(&out).expect("plain values")
                    )
                })
                .map_err(Failure::from)
        }
        Some(Cmd::ExportSsp { scenario, run, out }) => Scenario::load(&scenario)
            .and_then(|s| cosim::ssp::export_run(&s, &run, &out))
            .map(|e| {
                println!(
                    "{}: {} components, {} connections, {} parameter values",
                    e.path.display(),
                    e.components,
                    e.connections,
                    e.parameters
                );
                for n in &e.notes {
                    println!("  note: {n}");
                }
            })
            .map_err(Failure::from),
        Some(Cmd::Info { fmu }) if fmu.extension().is_some_and(|e| e == "ssp") => {
            info::describe_ssp(&fmu).map(|t| print!("{t}")).map_err(Failure::from)
        }
        Some(Cmd::Info { fmu }) => Fmu::open(&fmu)
            .map(|f| print!("{}", info::describe(&f)))
            .map_err(|e| Failure::from(cosim::Error::from(e))),
        Some(Cmd::Check { scenario }) => Scenario::load(&scenario).and_then(|s| {
            let plans = runner::check(&s, &elbow_experiment::methods())?;
            for p in &plans {
                println!(
                    "run {:?}: {} instances, {} connections, {} sources, {} columns, {} steps of {} s, {:?}, order {}",
                    p.name,
                    p.instances.len(),
                    p.connections.len(),
                    p.sources.len(),
                    p.columns.len(),
                    p.steps,
                    p.step,
                    p.algorithm,
                    p.order.iter().map(|&i| p.instances[i].name.as_str()).collect::<Vec<_>>().join(" -> ")
                );
                p.notes.iter().for_each(|n| println!("  {n}"));
            }
            println!("{}: ok", scenario.display());
            Ok(())
        })
        .map_err(Failure::from),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            if let Failure::Cosim(cosim::Error::Interrupted { .. }) = e {
                // Everything is written: end by the signal, as the user asked.
                cosim::guard::reraise_stop();
            }
            ExitCode::FAILURE
        }
    }
}
