//! Running a sweep's cases on a pool of threads, each case the scenario's runs and
//! identifications with its values set, every FMU instance its own; journaled as they
//! end, then the tables, the summary and the figures.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Instant;

use super::isolate::{run_case_isolated, Isolation};
use super::spec::{Case, Sweep};
use super::table::{fingerprint, Header, Journal, Record};
use crate::error::{Error, Result};
use crate::identification::Methods;
use crate::log::LogSink;
use crate::runner::Options as RunOptions;

/// Options of `orchestrator sweep`.
#[derive(Clone, Debug)]
pub struct Options {
    /// Output folder.
    pub out: PathBuf,
    /// Worker threads.
    pub jobs: usize,
    /// Run only shard (i, n), 1-based: the cases whose index is i − 1 modulo n.
    pub shard: Option<(u64, u64)>,
    /// Cases whose run CSVs are kept in `out/cases/<index>/`.
    pub keep_csv: Vec<u64>,
    /// After the sweep, run again the k cases with the largest value of a metric and
    /// keep their CSVs.
    pub keep_worst: Option<(usize, String)>,
    /// Draw the figures.
    pub figures: bool,
    /// No progress line, no summary printed.
    pub quiet: bool,
    /// The identification methods the scenario's `[[identification]]` may name.
    pub methods: Methods,
    /// Run each case in a child process (`--isolate`), so that a crash ends only its
    /// case; `None`: every case in this process, on the worker threads.
    pub isolate: Option<Isolation>,
}

/// What a sweep produced.
#[derive(Clone, Debug)]
pub struct Report {
    /// Cases in this folder's table.
    pub cases: usize,
    /// Of those, failed.
    pub failed: usize,
    /// Cases run now (the others came from the journal).
    pub ran: usize,
    /// `cases.csv`.
    pub csv: PathBuf,
    /// Figures written.
    pub figures: Vec<PathBuf>,
}

/// The metric columns of a sweep: every run's metrics in order, then each
/// identification's quantities as `<identification>.<quantity>`; `check` of case 0
/// resolves the scenario against the FMUs first, so a bad target is refused here, as is
/// a `[sweep] figures` naming no metric.
pub fn metric_columns(sweep: &Sweep, methods: &Methods) -> Result<Vec<String>> {
    let first = sweep.cases.first().ok_or_else(|| Error::Invalid {
        context: sweep.file.display().to_string(),
        message: "the sweep has no case".into(),
    })?;
    let scenario = sweep.scenario_of(first)?;
    let plans = crate::runner::check(&scenario, methods).map_err(|e| Error::Invalid {
        context: format!("{}: case 0", sweep.file.display()),
        message: e.to_string(),
    })?;
    let mut cols: Vec<String> = plans
        .iter()
        .flat_map(|p| p.metrics.iter().map(|m| m.name.clone()))
        .collect();
    for id in &scenario.identification {
        for q in methods.get(id)?.quantities() {
            cols.push(format!("{}.{q}", id.name));
        }
    }
    let columns = sweep.columns();
    if let Some(c) = cols.iter().find(|c| {
        columns.contains(&c.as_str())
            || ["index", "status", "error", "wall_time_s"].contains(&c.as_str())
    }) {
        return Err(Error::Invalid {
            context: sweep.file.display().to_string(),
            message: format!("the metric {c:?} has the name of a column of the table"),
        });
    }
    // Before any case runs (an inherited `figures` may name another scenario's metric).
    if let Some(n) = sweep.figures.iter().flatten().find(|n| !cols.contains(n)) {
        return Err(Error::Invalid {
            context: format!("{}: sweep.figures", sweep.file.display()),
            message: format!("no metric {n:?} (metrics: {})", cols.join(", ")),
        });
    }
    Ok(cols)
}

/// Runs one case in `dir` (created; the caller removes it unless `keep_csv`),
/// returning its metrics in the order of `metrics`. With `keep_csv` each run's CSV is
/// written in `dir`; without, the rows stay in memory (up to
/// [`crate::runner::MEMORY_LIMIT`] a run), and `dir` only gets the FMUs' log. An
/// interruption (SIGINT/SIGTERM) is returned as `Err`, as it is not an outcome of the
/// case.
pub fn run_case(
    sweep: &Sweep,
    case: &Case,
    metrics: &[String],
    dir: &Path,
    keep_csv: bool,
    methods: &Methods,
) -> std::result::Result<Record, Error> {
    let started = Instant::now();
    let result = (|| -> Result<BTreeMap<String, Option<f64>>> {
        let scenario = sweep.scenario_of(case)?;
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let log = Arc::new(LogSink::file_only(&dir.join("fmu.log"))?);
        let opts = RunOptions {
            out: dir.to_owned(),
            quiet: true,
            methods: methods.clone(),
            in_memory: !keep_csv,
        };
        let (runs, identified) = crate::runner::run_runs(&scenario, &opts, &log, None)?;
        let mut values: BTreeMap<String, Option<f64>> = BTreeMap::new();
        for r in runs {
            values.extend(r.metrics);
        }
        for (name, id) in identified {
            for (q, v) in id.fitted.quantities {
                values.insert(format!("{name}.{q}"), Some(v));
            }
        }
        Ok(values)
    })();
    let wall_time_s = started.elapsed().as_secs_f64();
    match result {
        Err(e @ Error::Interrupted { .. }) => Err(e),
        Ok(values) => Ok(Record {
            index: case.index,
            metrics: metrics
                .iter()
                .map(|m| values.get(m).copied().flatten())
                .collect(),
            error: None,
            wall_time_s,
        }),
        Err(e) => Ok(Record {
            index: case.index,
            metrics: vec![None; metrics.len()],
            // One line: the message is a cell of the CSV.
            error: Some(e.to_string().replace(['\n', '\r'], " ")),
            wall_time_s,
        }),
    }
}

/// The cases of a shard (all of them without one).
pub fn shard_cases(sweep: &Sweep, shard: Option<(u64, u64)>) -> Vec<&Case> {
    sweep
        .cases
        .iter()
        .filter(|c| shard.is_none_or(|(i, n)| c.index % n == i - 1))
        .collect()
}

enum Msg {
    Done(Record),
    Interrupted(Error),
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into())
}

/// The progress line on stderr: cases done, failed, elapsed and the time left.
struct Progress {
    total: usize,
    done: usize,
    failed: usize,
    started: Instant,
    ran: usize,
    last: Option<Instant>,
    quiet: bool,
}

impl Progress {
    fn show(&mut self, force: bool) {
        if self.quiet {
            return;
        }
        if !force && self.last.is_some_and(|t| t.elapsed().as_millis() < 200) {
            return;
        }
        self.last = Some(Instant::now());
        let el = self.started.elapsed().as_secs_f64();
        let left = if self.ran > 0 {
            let per = el / self.ran as f64;
            format!("{:.0} s left", per * (self.total - self.done) as f64)
        } else {
            "time left unknown".into()
        };
        eprint!(
            "\r{}/{} cases done, {} failed, {:.0} s, {left}   ",
            self.done, self.total, self.failed, el
        );
        if force {
            eprintln!();
        }
    }
}

/// Runs the sweep (or its shard) into `opts.out`, resuming from the folder's journal.
pub fn run(sweep: &Sweep, opts: &Options) -> Result<Report> {
    // The check of case 0 and the reruns of --keep-worst unpack each FMU once.
    let _reuse = fmi2_host::ReuseUnpacked::begin();
    let metrics = metric_columns(sweep, &opts.methods)?;
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io(&opts.out, e))?;
    crate::guard::install();
    let _lock = crate::output::Lock::acquire(&opts.out)?;
    let header = Header {
        fingerprint: fingerprint(sweep, &metrics),
        cases: sweep.cases.len() as u64,
        shard: opts.shard,
        metrics: metrics.clone(),
    };
    let (mut journal, earlier) = Journal::open(&opts.out, &header, &sweep.file)?;
    let mine = shard_cases(sweep, opts.shard);
    // The records in the order the cases end (sorted at the end), and which cases have
    // one: a list, not a map, whose nodes would take more memory than the records.
    let mut records: Vec<Record> = Vec::with_capacity(mine.len().max(earlier.len()));
    let mut done = vec![false; sweep.cases.len()];
    for r in earlier {
        if r.index as usize >= sweep.cases.len() || r.metrics.len() != metrics.len() {
            return Err(Error::Invalid {
                context: opts.out.join(super::table::JOURNAL).display().to_string(),
                message: format!("case {} does not fit this sweep", r.index),
            });
        }
        done[r.index as usize] = true;
        records.push(r);
    }
    let pending: Vec<&Case> = mine
        .iter()
        .copied()
        .filter(|c| !done[c.index as usize])
        .collect();
    drop(done);
    let work = opts.out.join(".work");
    let mut progress = Progress {
        total: mine.len(),
        done: mine.len() - pending.len(),
        failed: records.iter().filter(|r| r.error.is_some()).count(),
        started: Instant::now(),
        ran: 0,
        last: None,
        quiet: opts.quiet,
    };
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<Msg>();
    let mut interrupted = None;
    let mut write_error = None;
    std::thread::scope(|scope| {
        for _ in 0..opts.jobs.max(1).min(pending.len().max(1)) {
            let tx = tx.clone();
            let (pending, next, stop, metrics, work) = (&pending, &next, &stop, &metrics, &work);
            scope.spawn(move || {
                // This worker's cases share one unpacked copy of each FMU (its library
                // loaded once), so a sweep's memory does not grow with its case count.
                let _reuse = fmi2_host::ReuseUnpacked::begin();
                loop {
                    if stop.load(Ordering::Relaxed) || crate::guard::stop_signal().is_some() {
                        return;
                    }
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = pending.get(i) else { return };
                    let keep = opts.keep_csv.contains(&case.index);
                    let dir = if keep {
                        opts.out.join("cases").join(case.index.to_string())
                    } else {
                        work.join(case.index.to_string())
                    };
                    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match &opts
                        .isolate
                    {
                        Some(iso) => run_case_isolated(sweep, case, metrics, &dir, keep, iso),
                        None => run_case(sweep, case, metrics, &dir, keep, &opts.methods),
                    }));
                    if !keep {
                        let _ = std::fs::remove_dir_all(&dir);
                    }
                    let msg = match r {
                        Ok(Ok(rec)) => Msg::Done(rec),
                        Ok(Err(e)) => Msg::Interrupted(e),
                        Err(p) => Msg::Done(Record {
                            index: case.index,
                            metrics: vec![None; metrics.len()],
                            error: Some(format!("panic: {}", panic_text(&*p))),
                            wall_time_s: 0.0,
                        }),
                    };
                    if tx.send(msg).is_err() {
                        return;
                    }
                }
            });
        }
        drop(tx);
        for msg in rx {
            match msg {
                Msg::Done(rec) => {
                    if write_error.is_none() {
                        if let Err(e) = journal.append(&rec) {
                            stop.store(true, Ordering::Relaxed);
                            write_error = Some(e);
                        }
                    }
                    progress.done += 1;
                    progress.ran += 1;
                    progress.failed += usize::from(rec.error.is_some());
                    records.push(rec);
                    progress.show(false);
                }
                Msg::Interrupted(e) => {
                    stop.store(true, Ordering::Relaxed);
                    interrupted.get_or_insert(e);
                }
            }
        }
    });
    let _ = std::fs::remove_dir(&work);
    progress.show(true);
    if let Some(e) = write_error {
        return Err(e);
    }
    if let Some(e) = interrupted {
        return Err(e);
    }
    if let Some(sig) = crate::guard::stop_signal() {
        return Err(Error::Interrupted {
            signal: sig,
            time: f64::NAN,
        });
    }
    let ran = progress.ran;
    // In index order, each case once (a case the journal holds twice: its last record),
    // and only this shard's.
    let mut rows = records;
    rows.sort_by_key(|r| r.index);
    rows.dedup_by(|later, earlier| {
        let same = later.index == earlier.index;
        if same {
            std::mem::swap(later, earlier);
        }
        same
    });
    rows.retain(|r| opts.shard.is_none_or(|(i, n)| r.index % n == i - 1));
    finish(sweep, &metrics, &rows, opts, ran)
}

/// The tables, the summary and figures of `rows` (complete, in index order), and the
/// worst cases run again with their CSVs when asked.
pub fn finish(
    sweep: &Sweep,
    metrics: &[String],
    rows: &[Record],
    opts: &Options,
    ran: usize,
) -> Result<Report> {
    let (csv, _) = super::table::write_tables(&opts.out, sweep, metrics, rows)?;
    let figures = if opts.figures {
        super::figures::draw(sweep, metrics, rows, &opts.out)?
    } else {
        Vec::new()
    };
    let text = super::summary::write(sweep, metrics, rows, &figures, &opts.out)?;
    if let Some((k, metric)) = &opts.keep_worst {
        let m = metrics
            .iter()
            .position(|n| n == metric)
            .ok_or_else(|| Error::Invalid {
                context: "--keep-worst".into(),
                message: format!("no metric {metric:?} (metrics: {})", metrics.join(", ")),
            })?;
        for r in super::summary::worst(rows, m, *k) {
            let dir = opts.out.join("cases").join(r.index.to_string());
            // Deterministic: the case gives the same metrics again, now with its CSVs.
            run_case(
                sweep,
                &sweep.cases[r.index as usize],
                metrics,
                &dir,
                true,
                &opts.methods,
            )?;
        }
    }
    if !opts.quiet {
        print!("{text}");
        println!("results in {}", opts.out.display());
    }
    Ok(Report {
        cases: rows.len(),
        failed: rows.iter().filter(|r| r.error.is_some()).count(),
        ran,
        csv,
        figures,
    })
}

/// Joins the folders of shards (or any folders of cases of this sweep) into `opts.out`:
/// every case once, the same table as the unsharded sweep.
pub fn merge(sweep: &Sweep, dirs: &[PathBuf], opts: &Options) -> Result<Report> {
    let _reuse = fmi2_host::ReuseUnpacked::begin();
    let metrics = metric_columns(sweep, &opts.methods)?;
    let print = fingerprint(sweep, &metrics);
    let mut records: BTreeMap<u64, Record> = BTreeMap::new();
    for d in dirs {
        let path = d.join(super::table::JOURNAL);
        let (h, rs, _) = super::table::read(&path)?;
        if h.fingerprint != print || h.metrics != metrics {
            return Err(Error::Invalid {
                context: path.display().to_string(),
                message: format!(
                    "the journal is of another sweep than {} (other cases, scenario or metrics)",
                    sweep.file.display()
                ),
            });
        }
        for r in rs {
            if let Some(old) = records.get(&r.index) {
                if old
                    .metrics
                    .iter()
                    .map(|m| m.map(f64::to_bits))
                    .ne(r.metrics.iter().map(|m| m.map(f64::to_bits)))
                    || old.error != r.error
                {
                    return Err(Error::Invalid {
                        context: path.display().to_string(),
                        message: format!(
                            "case {} is also in another folder, with other results",
                            r.index
                        ),
                    });
                }
                continue;
            }
            records.insert(r.index, r);
        }
    }
    let missing: Vec<u64> = (0..sweep.cases.len() as u64)
        .filter(|i| !records.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let first: Vec<String> = missing.iter().take(10).map(u64::to_string).collect();
        return Err(Error::Invalid {
            context: "--merge".into(),
            message: format!(
                "{} of {} cases are in none of the folders (cases {}{}): a shard not run or not finished?",
                missing.len(),
                sweep.cases.len(),
                first.join(", "),
                if missing.len() > 10 { ", ..." } else { "" }
            ),
        });
    }
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io(&opts.out, e))?;
    let _lock = crate::output::Lock::acquire(&opts.out)?;
    let rows: Vec<Record> = records.into_values().collect();
    finish(sweep, &metrics, &rows, opts, 0)
}
