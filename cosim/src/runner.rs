//! Running a whole scenario: each run into its CSV, metrics, figures, `summary.json`
//! and the terminal summary; and `check`, which resolves everything without running.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::error::{Error, Result};
use crate::identification::{Identified, Methods};
use crate::log::LogSink;
use crate::master::Simulation;
use crate::plan::{effective_run, plan_run, run_instances, RunPlan};
use crate::record::Destination;
use crate::scenario::{MetricSpec, RunSpec, Scenario};
use crate::table::{Source, Table};
use fmi2_host::Fmu;

/// Options of a scenario run.
#[derive(Clone, Debug)]
pub struct Options {
    /// Output folder (created).
    pub out: PathBuf,
    /// No progress bar, FMU messages below warning level not printed.
    pub quiet: bool,
    /// The identification methods a scenario's `[[identification]]` may name.
    pub methods: Methods,
    /// Keep each run's rows in memory rather than writing `<out>/<run>.csv`, for runs
    /// whose rows take at most [`MEMORY_LIMIT`] (a run longer than that is written as
    /// usual): what a sweep case does when none of its CSVs is kept ([`run_runs`]
    /// drops each run's rows once its metrics and identifications have read them). Not
    /// for [`run_scenario`], whose figures and `summary.json` need the CSVs. Such a run
    /// records (and gets from its FMUs) only the columns its metrics and
    /// identifications read ([`columns_read`]): nothing else reads its rows, so its
    /// metrics are those of the full run, and a NaN in an output it does not record
    /// goes unreported.
    pub in_memory: bool,
}

pub use crate::record::MEMORY_LIMIT;

/// What one run produced.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    /// Run name.
    pub name: String,
    /// Its description.
    pub description: Option<String>,
    /// Communication steps done.
    pub steps: u64,
    /// Step size.
    pub step_size: f64,
    /// t0.
    pub start: f64,
    /// End time t0 + n h.
    pub stop: f64,
    /// "gauss-seidel" or "jacobi".
    pub algorithm: crate::scenario::Algorithm,
    /// Exchange order.
    pub order: Vec<String>,
    /// Exchanges of the initialization fixed point.
    pub init_iterations: usize,
    /// Wall time from the first fmi2Instantiate to the last fmi2Terminate, in s.
    pub wall_time_s: f64,
    /// The CSV (not written when the rows were kept in memory, in `table`).
    pub csv: PathBuf,
    /// The rows while they are kept in memory ([`Options::in_memory`]): from the end of
    /// the run until [`run_runs`] has fitted its identifications.
    #[serde(skip)]
    pub table: Option<Arc<Table>>,
    /// Metrics (null when undefined).
    pub metrics: BTreeMap<String, Option<f64>>,
    /// Set when an FMU asked to end the simulation before the stop time.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ended_early: Option<crate::master::EarlyEnd>,
    /// Recorded columns that held NaN (outputs only recorded; a NaN in a connected
    /// output ends the run), each with the time of its first NaN.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub nan_columns: BTreeMap<String, f64>,
}

impl RunReport {
    /// Where the run's rows are read from: its table, or else its CSV.
    pub fn rows(&self) -> Source<'_> {
        match &self.table {
            Some(t) => Source::Memory(t),
            None => Source::Csv(&self.csv),
        }
    }
}

/// What a scenario produced.
#[derive(Clone, Debug)]
pub struct ScenarioReport {
    /// Scenario name.
    pub name: String,
    /// The runs.
    pub runs: Vec<RunReport>,
    /// Figure files.
    pub figures: Vec<PathBuf>,
    /// The summary.json.
    pub summary: PathBuf,
    /// Identified parameters by identification name.
    pub identified: BTreeMap<String, Identified>,
}

/// Opens the FMUs of a run (checking version, co-simulation and binary presence).
pub fn open_fmus(scenario: &Scenario, run: &RunSpec) -> Result<Vec<Fmu>> {
    run_instances(scenario, run)?
        .iter()
        .map(|n| {
            let path = scenario.resolve_path(&scenario.fmu[n].path)?;
            if !fmi2_host::archive::exists(&path) {
                return Err(Error::Invalid {
                    context: format!("fmu.{n}"),
                    message: format!(
                        "the FMU {} does not exist ({})",
                        path.display(),
                        scenario.explain_path(&scenario.fmu[n].path)
                    ),
                });
            }
            let fmu = Fmu::open(&path)?;
            fmu.binary_path()?;
            Ok(fmu)
        })
        .collect()
}

/// Resolves every run of the scenario against its FMUs without instantiating
/// anything: names, types, causalities, units, GUID pins, binaries, time grids, and
/// each identification against `methods`.
pub fn check(scenario: &Scenario, methods: &Methods) -> Result<Vec<RunPlan>> {
    let mut plans = Vec::new();
    let mut metric_names: BTreeMap<String, String> = BTreeMap::new();
    if scenario.run.is_empty() {
        return Err(Error::Invalid {
            context: scenario.file.display().to_string(),
            message: "the scenario has no [[run]]".into(),
        });
    }
    for run in &scenario.run {
        if scenario.run.iter().filter(|r| r.name == run.name).count() > 1 {
            return Err(Error::Invalid {
                context: format!("run {:?}", run.name),
                message: "two runs have this name".into(),
            });
        }
        let run = &effective_run(scenario, run, None)?;
        crate::metrics::validate(&run.name, &run.metric)?;
        let fmus = open_fmus(scenario, run)?;
        let mds: Vec<_> = fmus.iter().map(|f| &f.model_description).collect();
        let plan = plan_run(scenario, run, &mds)?;
        for (ip, f) in plan.instances.iter().zip(&fmus) {
            if let Some(pin) = &ip.guid {
                if *pin != f.model_description.guid {
                    return Err(Error::GuidMismatch {
                        instance: ip.name.clone(),
                        path: f.path.clone(),
                        expected: pin.clone(),
                        found: f.model_description.guid.clone(),
                    });
                }
            }
        }
        for m in &run.metric {
            if ["steps", "wall_time_s", "scenario", "runs", "figures"].contains(&m.name.as_str()) {
                return Err(Error::Invalid {
                    context: format!("run {:?}: metric {:?}", run.name, m.name),
                    message: "this name is reserved in summary.json".into(),
                });
            }
            if let Some(other) = metric_names.insert(m.name.clone(), run.name.clone()) {
                return Err(Error::Invalid {
                    context: format!("run {:?}: metric {:?}", run.name, m.name),
                    message: format!("run {other:?} already has a metric of this name"),
                });
            }
        }
        plans.push(plan);
    }
    for id in &scenario.identification {
        let fit = methods.configure(id)?;
        if scenario
            .identification
            .iter()
            .filter(|i| i.name == id.name)
            .count()
            > 1
        {
            return Err(Error::Invalid {
                context: id.context(),
                message: "two identifications have this name".into(),
            });
        }
        let Some(p) = plans.iter().find(|p| p.name == id.run) else {
            return Err(Error::UnknownInstance {
                context: format!("{}: run", id.context()),
                name: id.run.clone(),
                suggestions: fmi2_schema::model_description::closest(
                    &id.run,
                    plans.iter().map(|p| p.name.as_str()),
                ),
            });
        };
        for col in fit.columns() {
            if !p.columns.iter().any(|(n, _)| *n == col) {
                return Err(Error::Invalid {
                    context: id.context(),
                    message: format!("run {:?} does not record {col:?}", id.run),
                });
            }
        }
    }
    for f in &scenario.figure {
        for (axis, range) in [("x_range", f.x_range), ("y_range", f.y_range)] {
            if let Some([a, b]) = range {
                if !(a.is_finite() && b.is_finite() && a < b) {
                    return Err(Error::Invalid {
                        context: format!("figure {:?}", f.name),
                        message: format!("{axis} = [{a}, {b}] must be finite and increasing"),
                    });
                }
            }
        }
        let marks = f.mark_jumps.iter().map(|m| (&m.run, &m.signal, None));
        let series = f
            .series
            .iter()
            .map(|s| (&s.run, &s.signal, s.relative_error_to.as_ref()));
        for (run, signal, rel) in series.chain(marks) {
            let Some(p) = plans.iter().find(|p| &p.name == run) else {
                return Err(Error::UnknownInstance {
                    context: format!("figure {:?}", f.name),
                    name: run.clone(),
                    suggestions: fmi2_schema::model_description::closest(
                        run,
                        plans.iter().map(|p| p.name.as_str()),
                    ),
                });
            };
            for sig in std::iter::once(signal).chain(rel) {
                if !p.columns.iter().any(|(n, _)| n == sig) {
                    return Err(Error::Invalid {
                        context: format!("figure {:?}", f.name),
                        message: format!("run {run:?} does not record {sig:?}"),
                    });
                }
            }
        }
    }
    Ok(plans)
}

/// The recorded columns read once `run` is over: its metrics' signals and references,
/// and the columns of the identifications fitted on it.
pub fn columns_read(
    scenario: &Scenario,
    run: &RunSpec,
    methods: &Methods,
) -> Result<BTreeSet<String>> {
    let mut read: BTreeSet<String> = run
        .metric
        .iter()
        .flat_map(MetricSpec::columns)
        .cloned()
        .collect();
    for id in scenario.identification.iter().filter(|i| i.run == run.name) {
        read.extend(methods.configure(id)?.columns());
    }
    Ok(read)
}

/// Runs one run: opens its FMUs, simulates into `<out>/<run>.csv`, computes metrics.
pub fn execute_run(
    scenario: &Scenario,
    run: &RunSpec,
    opts: &Options,
    log: Arc<LogSink>,
) -> Result<RunReport> {
    let mut fmus = open_fmus(scenario, run)?;
    let mds: Vec<_> = fmus.iter().map(|f| &f.model_description).collect();
    let mut plan = plan_run(scenario, run, &mds)?;
    if opts.in_memory {
        let read = columns_read(scenario, run, &opts.methods)?;
        plan.columns.retain(|(name, _)| read.contains(name));
    }
    plan.notes
        .iter()
        .for_each(|n| log.note(&format!("run {:?}: {n}", run.name)));
    let csv = opts.out.join(format!("{}.csv", run.name));
    let label = csv.display().to_string();
    let rows = plan.steps.saturating_add(1);
    let to = if opts.in_memory && Table::fits(rows, plan.columns.len()) {
        Destination::Memory(&label)
    } else {
        Destination::Csv(&csv)
    };
    let started = Instant::now();
    let mut sim = Simulation::new(&plan, &mut fmus, log.clone(), to)?;
    sim.initialize()?;
    let bar = indicatif::ProgressBar::hidden();
    let mut shown = false;
    while sim.step()? {
        // Show a progress bar only for runs that last more than a second.
        if sim.steps_done() % 256 == 0 && !opts.quiet {
            if !shown && started.elapsed() > Duration::from_secs(1) {
                bar.set_length(sim.steps_total());
                bar.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{msg} [{bar:40}] {pos}/{len} steps, eta {eta}",
                    )
                    .expect("static template")
                    .progress_chars("=> "),
                );
                bar.set_message(run.name.clone());
                bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                shown = true;
            }
            if shown {
                bar.set_position(sim.steps_done());
            }
        }
    }
    let ended_early = sim.ended_early().cloned();
    let nan_columns = sim.nan_columns();
    let stats = sim.finish()?;
    for (column, t) in &nan_columns {
        log.warning(&format!(
            "run {:?}: the recorded output {column} holds NaN, first at t = {t}; the CSV \
             keeps it as recorded, and metrics on that column are not numbers",
            run.name
        ));
    }
    let wall = started.elapsed().as_secs_f64();
    if let Some(e) = &ended_early {
        log.note(&format!(
            "run {:?} ended early at t = {}: instance {:?} asked to end the simulation \
             (fmi2DoStep answered fmi2Discard and fmi2Terminated is true; \
             fmi2LastSuccessfulTime = {}); every row up to t = {} is kept",
            run.name, e.time, e.instance, e.last_successful_time, e.time
        ));
    }
    if shown {
        bar.finish_and_clear();
    }
    drop(fmus);
    let table = stats.table.map(Arc::new);
    let rows = table.as_deref().map_or(Source::Csv(&csv), Source::Memory);
    let metrics = crate::metrics::compute(rows, &plan.metrics)?;
    Ok(RunReport {
        name: run.name.clone(),
        description: run.description.clone(),
        steps: stats.steps,
        step_size: plan.step,
        start: plan.start,
        stop: plan.time(stats.steps),
        algorithm: plan.algorithm,
        order: plan
            .order
            .iter()
            .map(|&i| plan.instances[i].name.clone())
            .collect(),
        init_iterations: stats.init_iterations,
        wall_time_s: wall,
        csv,
        table,
        metrics,
        ended_early,
        nan_columns: nan_columns.into_iter().collect(),
    })
}

/// Runs every run of the scenario, then writes figures, `summary.json` and prints the
/// summary table (unless quiet).
pub fn run_scenario(scenario: &Scenario, opts: &Options) -> Result<ScenarioReport> {
    if opts.in_memory {
        return Err(Error::Invalid {
            context: scenario.file.display().to_string(),
            message: "a scenario run writes its CSVs (its figures and summary.json name them); \
                      rows in memory are for sweep cases (runner::run_runs)"
                .into(),
        });
    }
    // The check and every run open the same archives: each is unpacked once for all of
    // them, so its library is loaded once (and what it builds once per process, like the
    // arm's path table, is built once), as for the cases of a sweep worker.
    let _reuse = fmi2_host::ReuseUnpacked::begin();
    check(scenario, &opts.methods)?;
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io(&opts.out, e))?;
    crate::guard::install();
    let _lock = crate::output::Lock::acquire(&opts.out)?;
    let status = crate::output::Status::start(&opts.out, scenario)?;
    let result = run_all(scenario, opts, &status);
    match &result {
        Ok(_) => status.finish("complete", ""),
        Err(e @ Error::Interrupted { .. }) => status.finish("interrupted", &e.to_string()),
        Err(e) => status.finish("failed", &e.to_string()),
    }
    crate::guard::set_status_hook(None);
    result
}

fn run_all(
    scenario: &Scenario,
    opts: &Options,
    status: &crate::output::Status,
) -> Result<ScenarioReport> {
    let log = Arc::new(LogSink::new(Some(&opts.out.join("fmu.log")), opts.quiet)?);
    let (runs, identified) = run_runs(scenario, opts, &log, Some(status))?;
    let csv_of_run: BTreeMap<String, PathBuf> = runs
        .iter()
        .map(|r| (r.name.clone(), r.csv.clone()))
        .collect();
    let mut figures = Vec::new();
    let columns = crate::plot::RunColumns::read(&scenario.figure, &csv_of_run);
    for f in &scenario.figure {
        figures.extend(crate::plot::render(f, &csv_of_run, &columns, &opts.out)?);
    }
    let name = scenario.name.clone().unwrap_or_default();
    let summary = opts.out.join("summary.json");
    write_summary(
        &summary,
        &name,
        &scenario.file,
        &runs,
        &identified,
        &figures,
    )?;
    if !opts.quiet {
        print!("{}", summary_table(&name, &runs, &identified));
        println!("results in {}", opts.out.display());
    }
    Ok(ScenarioReport {
        name,
        runs,
        figures,
        summary,
        identified,
    })
}

/// The runs of a scenario and its identifications, in order, each run's CSV in
/// `opts.out`, without figures or summary (what one case of a sweep does); `status`,
/// when given, follows each run.
pub fn run_runs(
    scenario: &Scenario,
    opts: &Options,
    log: &Arc<LogSink>,
    status: Option<&crate::output::Status>,
) -> Result<(Vec<RunReport>, BTreeMap<String, Identified>)> {
    let status_run = |name: &str, state: &str, message: &str| {
        if let Some(s) = status {
            s.run(name, state, message);
        }
    };
    let mut runs = Vec::new();
    let mut identified = BTreeMap::new();
    for run in &scenario.run {
        log.note(&format!("run {:?} ...", run.name));
        status_run(&run.name, "running", "");
        let effective = effective_run(scenario, run, Some(&identified))?;
        let r = execute_run(scenario, &effective, opts, log.clone());
        log.flush();
        match &r {
            Ok(rep) => match &rep.ended_early {
                Some(e) => status_run(
                    &run.name,
                    "ended early",
                    &format!(
                        "instance {:?} asked to end the simulation at t = {}",
                        e.instance, e.time
                    ),
                ),
                None => status_run(&run.name, "complete", ""),
            },
            Err(e) => status_run(&run.name, "failed", &e.to_string()),
        }
        let mut r = r?;
        // Identifications fitted on this run, for the runs after it.
        for id in scenario.identification.iter().filter(|i| i.run == run.name) {
            let result = opts.methods.identify(id, r.rows())?;
            log.note(&format!(
                "identification {:?} on run {:?}: {}",
                id.name, run.name, result.fitted.note
            ));
            identified.insert(id.name.clone(), result);
        }
        // Read by its metrics and identifications: a case holds one run's rows at a time.
        r.table = None;
        runs.push(r);
    }
    Ok((runs, identified))
}

fn write_summary(
    path: &Path,
    name: &str,
    file: &Path,
    runs: &[RunReport],
    identified: &BTreeMap<String, Identified>,
    figures: &[PathBuf],
) -> Result<()> {
    let mut top = serde_json::Map::new();
    top.insert("scenario".into(), name.into());
    top.insert("file".into(), file.display().to_string().into());
    for r in runs {
        for (k, v) in &r.metrics {
            top.insert(k.clone(), serde_json::to_value(v).expect("plain value"));
        }
    }
    top.insert(
        "steps".into(),
        runs.iter().map(|r| r.steps).sum::<u64>().into(),
    );
    top.insert(
        "wall_time_s".into(),
        runs.iter().map(|r| r.wall_time_s).sum::<f64>().into(),
    );
    if !identified.is_empty() {
        top.insert(
            "identified".into(),
            serde_json::to_value(identified).expect("serializable"),
        );
    }
    top.insert(
        "runs".into(),
        serde_json::to_value(runs).expect("serializable"),
    );
    top.insert(
        "figures".into(),
        figures
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .into(),
    );
    let text = serde_json::to_string_pretty(&serde_json::Value::Object(top)).expect("serializable");
    crate::output::write_atomically(path, (text + "\n").as_bytes())
}

/// The terminal summary: one line per run, then every metric.
pub fn summary_table(
    name: &str,
    runs: &[RunReport],
    identified: &BTreeMap<String, Identified>,
) -> String {
    let mut s = format!("\nscenario {name}\n");
    s += &format!(
        "  {:<24} {:>9} {:>9} {:>12}  {}\n",
        "run", "steps", "h (s)", "wall (s)", "order"
    );
    for r in runs {
        s += &format!(
            "  {:<24} {:>9} {:>9} {:>12.4}  {}\n",
            r.name,
            r.steps,
            r.step_size,
            r.wall_time_s,
            r.order.join(" -> ")
        );
    }
    let metrics: Vec<(&String, &Option<f64>, &String)> = runs
        .iter()
        .flat_map(|r| r.metrics.iter().map(move |(k, v)| (k, v, &r.name)))
        .collect();
    if !metrics.is_empty() {
        s += &format!("\n  {:<50} {:>14}  {}\n", "metric", "value", "run");
        for (k, v, run) in metrics {
            let v = v.map_or("undefined".to_owned(), |v| format!("{v:.6}"));
            s += &format!("  {k:<50} {v:>14}  {run}\n");
        }
    }
    for (n, id) in identified {
        s += &format!(
            "\n  identification {n:?} on run {:?}{}",
            id.run, id.fitted.summary
        );
    }
    s
}
