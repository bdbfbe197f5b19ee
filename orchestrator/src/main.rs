//! `orchestrator`: run FMI 2.0 co-simulation scenarios.
//!
//! With no argument it runs the paper's experiment (`scenarios/paper.toml`) into
//! `results/paper/`, building the project's FMUs first if needed.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use orchestrator::fmu::Fmu;
use orchestrator::runner::{self, Options};
use orchestrator::scenario::Scenario;
use orchestrator::{info, paper, Result};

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

#[derive(Subcommand)]
enum Cmd {
    /// Run a scenario: CSV per run, summary.json, figures.
    Run {
        /// The scenario file.
        scenario: PathBuf,
        /// Output folder (default results/<scenario name>).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Show an FMU's capabilities and variables.
    Info {
        /// An .fmu file or unpacked folder.
        fmu: PathBuf,
    },
    /// Resolve every name, type, causality and unit of a scenario without running it.
    Check {
        /// The scenario file.
        scenario: PathBuf,
    },
}

fn run_scenario(path: &Path, out: PathBuf, quiet: bool, build: bool) -> Result<()> {
    let scenario = Scenario::load(path)?;
    if build {
        paper::ensure_fmus(&scenario, quiet)?;
    }
    runner::run_scenario(&scenario, &Options { out, quiet })?;
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => run_scenario(&paper::paper_scenario(), paper::paper_out(), cli.quiet, true),
        Some(Cmd::Run { scenario, out }) => {
            let out = out.unwrap_or_else(|| {
                PathBuf::from("results").join(scenario.file_stem().unwrap_or_default())
            });
            run_scenario(&scenario, out, cli.quiet, false)
        }
        Some(Cmd::Info { fmu }) => Fmu::open(&fmu).map(|f| print!("{}", info::describe(&f))),
        Some(Cmd::Check { scenario }) => Scenario::load(&scenario).and_then(|s| {
            let plans = runner::check(&s)?;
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
            }
            println!("{}: ok", scenario.display());
            Ok(())
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
