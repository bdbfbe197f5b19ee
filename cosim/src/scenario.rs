//! Scenario files (TOML): which FMUs, their parameters, how they are connected, what
//! drives the unconnected inputs, how long and how finely to simulate, what to record,
//! which metrics to compute and which figures to draw. One file may hold several runs
//! (the paper's has a human-alone run and an assisted run).
//!
//! ```toml
//! [experiment]                 # defaults for every run
//! start = 0.0
//! stop = 20.0
//! step = 0.001
//! algorithm = "gauss-seidel"   # or "jacobi"
//!
//! [fmu.arm]                    # an instance called "arm"
//! path = "${CARGO_TARGET_DIR:-../target}/fmu/arm.fmu"   # relative to this file
//! parameters = { theta_start = 0.0 }
//!
//! [[run]]
//! name = "assisted"
//! instances = ["arm", "controller"]
//! connections = ["arm.theta -> controller.theta", "controller.tau_robot -> arm.tau_robot"]
//! record = ["arm.theta", "controller.theta_d"]
//! [[run.source]]               # drives an unconnected input
//! target = "arm.excitation.BIClong"
//! kind = "table"
//! file = "excitation.csv"
//! column = "BIClong"
//! ```
//!
//! Every table rejects unknown keys, so a misspelt key is an error with its line and
//! column rather than a silently ignored setting.
//!
//! Rules checked when the file is read (so by `check` and by `run` before anything is
//! written):
//! - run and figure names become file names in the output folder: see
//!   [`check_file_name`]; they are also unique.
//!
//! Rules checked when a run is planned against its FMUs (`check` does it for every run):
//! - the time grid (`crate::plan::time_grid`): finite `start < stop`, finite `step > 0`,
//!   a whole number of steps, at most `crate::plan::MAX_STEPS` of them.
//! - a run's `instances` names each instance once.
//! - `init_max_iterations` >= 1, and >= 2 when the run has connections; `init_tolerance`
//!   finite and >= 0; `tolerance` finite and > 0.
//! - two names of one alias (one value reference of one type) are not both set.
//! - a value set is within its variable's `min`/`max` and, for an Enumeration, one of
//!   its items.
//! - parameters, inputs and any other non-constant variable with `initial="exact"` or
//!   `"approx"` (outputs included) can be set, as FMI 2.0 lets a master before
//!   initialization.
//! - `start`, `stop`, `step` not given (even no `[experiment]`) come from the FMUs'
//!   `<DefaultExperiment>` when those that declare it agree, and the plan says so
//!   (`RunPlan::notes`); disagreeing FMUs are an error giving each one's value.
//! - a table `file`: times finite and increasing, values finite.
//! - under `algorithm = "jacobi"` a loop through direct feedthrough is legal (one step
//!   of delay on each link); under Gauss-Seidel it needs an explicit `order`.
//!
//! `extends = "base.toml"` (relative to this file) starts from another scenario:
//! tables are merged key by key, this file's keys winning, and any other value
//! (arrays such as `[[run]]`, numbers, strings) replaces the base's. So a variant of
//! an experiment states only what differs, e.g. the controller's parameters.
//! Relative paths keep the folder of the file that wrote them: a base in another
//! folder has its FMU `path`s and table `file`s resolved against its own folder.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{Error, Result};

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The scenario this one starts from (already merged in by [`Scenario::load`]).
    pub extends: Option<String>,
    /// Short name (defaults to the file stem).
    pub name: Option<String>,
    /// What the scenario is about.
    pub description: Option<String>,
    /// Experiment defaults for all runs.
    #[serde(default)]
    pub experiment: ExperimentSpec,
    /// FMU instances by instance name.
    pub fmu: BTreeMap<String, FmuSpec>,
    /// Sources shared by every run: each drives its target in every run that has the
    /// target's instance, unless the run drives or connects that input itself.
    #[serde(default)]
    pub source: Vec<SignalFields>,
    /// The runs, executed in order.
    pub run: Vec<RunSpec>,
    /// Parameter identifications, each fitted on the CSV of a run as soon as that run
    /// is done; runs listing one in `use_identified` get its parameters.
    #[serde(default)]
    pub identification: Vec<crate::identification::IdentificationSpec>,
    /// Figures drawn from the runs' results.
    #[serde(default)]
    pub figure: Vec<FigureSpec>,
    /// Folder of the scenario file (set by [`Scenario::load`]); relative paths start here.
    #[serde(skip)]
    pub base_dir: PathBuf,
    /// The scenario file (set by [`Scenario::load`]).
    #[serde(skip)]
    pub file: PathBuf,
}

/// Master algorithm.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// All outputs read, then all inputs set, then all FMUs stepped: a one-step delay
    /// on every connection through a direct feedthrough, so an algebraic loop through
    /// direct feedthrough is legal (run in scenario order unless `order` is given).
    Jacobi,
    /// Outputs read and inputs set FMU by FMU in an order that follows the direct
    /// feedthrough dependencies, so values at a communication point are consistent.
    GaussSeidel,
}

/// Time grid and algorithm; every field optional so runs can override the defaults.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    /// Start time t0 (default: the FMUs' DefaultExperiment startTime, else 0).
    pub start: Option<f64>,
    /// Stop time; (stop - start) must be a whole number of steps (default: the FMUs'
    /// DefaultExperiment stopTime).
    pub stop: Option<f64>,
    /// Communication step h; t_k = t0 + k h (default: the FMUs' DefaultExperiment
    /// stepSize).
    pub step: Option<f64>,
    /// Tolerance passed to fmi2SetupExperiment (default: none, or the FMU's
    /// DefaultExperiment tolerance if it declares one).
    pub tolerance: Option<f64>,
    /// Master algorithm (default Gauss-Seidel).
    pub algorithm: Option<Algorithm>,
    /// Explicit Gauss-Seidel order of instance names (default: derived).
    pub order: Option<Vec<String>>,
    /// Maximum exchanges of the initialization fixed point (default 50; at least 2
    /// when the run has connections, since convergence compares two exchanges).
    pub init_max_iterations: Option<usize>,
    /// Relative change below which the initialization fixed point has converged
    /// (default 1e-12).
    pub init_tolerance: Option<f64>,
}

impl ExperimentSpec {
    /// Fields of `over` replace those of `self`.
    pub fn overridden_by(&self, over: &ExperimentSpec) -> ExperimentSpec {
        ExperimentSpec {
            start: over.start.or(self.start),
            stop: over.stop.or(self.stop),
            step: over.step.or(self.step),
            tolerance: over.tolerance.or(self.tolerance),
            algorithm: over.algorithm.or(self.algorithm),
            order: over.order.clone().or_else(|| self.order.clone()),
            init_max_iterations: over.init_max_iterations.or(self.init_max_iterations),
            init_tolerance: over.init_tolerance.or(self.init_tolerance),
        }
    }
}

/// One FMU instance.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuSpec {
    /// `.fmu` file or unpacked folder, relative to the scenario file; `${VAR}` and
    /// `${VAR:-default}` are expanded from the environment.
    pub path: String,
    /// If given, the FMU's GUID must be this one (pins the FMU version).
    pub guid: Option<String>,
    /// Parameters and start values by variable name: parameters, inputs, and other
    /// non-constant variables with `initial="exact"` or `"approx"`; each within its
    /// `min`/`max` and enumeration items. Nested tables are flattened with dots, so
    /// `excitation = { BIClong = 0.1 }` sets `excitation.BIClong`.
    #[serde(default)]
    pub parameters: BTreeMap<String, toml::Value>,
    /// Ask the FMU for debug logging (loggingOn of fmi2Instantiate).
    #[serde(default)]
    pub logging: bool,
}

/// One run: a set of instances, connected and driven, simulated once.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Name, also the stem of its CSV file.
    pub name: String,
    /// What the run shows.
    pub description: Option<String>,
    /// Instances taking part, each once (default: all).
    pub instances: Option<Vec<String>>,
    /// Experiment overrides for this run.
    #[serde(default)]
    pub experiment: ExperimentSpec,
    /// Parameter overrides, `"instance.variable" = value`.
    #[serde(default)]
    pub parameters: BTreeMap<String, toml::Value>,
    /// Identifications (by name) whose `assign` sets parameters of this run; they
    /// override `parameters`.
    #[serde(default)]
    pub use_identified: Vec<String>,
    /// Connections `"a.out -> b.in"`.
    #[serde(default)]
    pub connections: Vec<String>,
    /// Signal sources driving unconnected inputs.
    #[serde(default)]
    pub source: Vec<SignalFields>,
    /// Named signals computed by the master and recorded (e.g. a reference to compare
    /// against when no FMU outputs it).
    #[serde(default)]
    pub signal: Vec<SignalFields>,
    /// Recorded variables: `"instance.variable"`, `"instance.*"` (all its outputs), or
    /// the name of a signal.
    #[serde(default)]
    pub record: Vec<String>,
    /// Metrics computed from the recorded results.
    #[serde(default)]
    pub metric: Vec<MetricSpec>,
}

/// A signal source (`[[run.source]]`, with `target`) or a recorded signal
/// (`[[run.signal]]`, with `name`), written as one flat table such as
/// `{ target = "arm.tau_robot", kind = "constant", value = 0.0 }`;
/// [`SignalFields::kind`] checks and converts the fields.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignalFields {
    /// Sources: the input `"instance.variable"` it drives.
    pub target: Option<String>,
    /// Signals: the column name.
    pub name: Option<String>,
    /// `constant`, `sine` or `table`.
    pub kind: String,
    /// constant: the value.
    pub value: Option<toml::Value>,
    /// sine: amplitude.
    pub amplitude: Option<f64>,
    /// sine: angular frequency in rad/s.
    pub angular_frequency: Option<f64>,
    /// sine: frequency in Hz.
    pub frequency: Option<f64>,
    /// sine: phase in rad.
    pub phase: Option<f64>,
    /// sine: extra phase in multiples of pi.
    pub phase_pi: Option<f64>,
    /// sine: offset.
    pub offset: Option<f64>,
    /// sine: order of the time derivative.
    pub derivative: Option<u32>,
    /// multisine: amplitude of each term.
    pub amplitudes: Option<Vec<f64>>,
    /// multisine: angular frequency of each term (rad/s).
    pub angular_frequencies: Option<Vec<f64>>,
    /// multisine: phase of each term (rad).
    pub phases: Option<Vec<f64>>,
    /// multisine: phase of each term in multiples of pi.
    pub phases_pi: Option<Vec<f64>>,
    /// table: CSV file.
    pub file: Option<String>,
    /// table: column name.
    pub column: Option<String>,
    /// table: interpolation.
    pub interpolation: Option<Interpolation>,
}

impl SignalFields {
    /// Checks that exactly the fields of the kind are given and converts.
    pub fn kind(&self) -> std::result::Result<SignalKind, String> {
        let given: Vec<&str> = [
            ("value", self.value.is_some()),
            ("amplitude", self.amplitude.is_some()),
            ("angular_frequency", self.angular_frequency.is_some()),
            ("frequency", self.frequency.is_some()),
            ("phase", self.phase.is_some()),
            ("phase_pi", self.phase_pi.is_some()),
            ("offset", self.offset.is_some()),
            ("derivative", self.derivative.is_some()),
            ("amplitudes", self.amplitudes.is_some()),
            ("angular_frequencies", self.angular_frequencies.is_some()),
            ("phases", self.phases.is_some()),
            ("phases_pi", self.phases_pi.is_some()),
            ("file", self.file.is_some()),
            ("column", self.column.is_some()),
            ("interpolation", self.interpolation.is_some()),
        ]
        .into_iter()
        .filter(|(_, g)| *g)
        .map(|(n, _)| n)
        .collect();
        let allowed: &[&str] = match self.kind.as_str() {
            "constant" => &["value"],
            "sine" => &[
                "amplitude",
                "angular_frequency",
                "frequency",
                "phase",
                "phase_pi",
                "offset",
                "derivative",
            ],
            "multisine" => &[
                "amplitudes",
                "angular_frequencies",
                "phases",
                "phases_pi",
                "offset",
                "derivative",
            ],
            "table" => &["file", "column", "interpolation"],
            k => {
                return Err(format!(
                    "unknown kind {k:?} (expected constant, sine, multisine or table)"
                ))
            }
        };
        if let Some(bad) = given.iter().find(|g| !allowed.contains(g)) {
            return Err(format!("{bad:?} does not belong to kind = {:?}", self.kind));
        }
        let need = |o: bool, f: &str| {
            if o {
                Ok(())
            } else {
                Err(format!("kind = {:?} needs {f:?}", self.kind))
            }
        };
        Ok(match self.kind.as_str() {
            "constant" => {
                need(self.value.is_some(), "value")?;
                SignalKind::Constant {
                    value: self.value.clone().expect("checked"),
                }
            }
            "sine" => {
                need(self.amplitude.is_some(), "amplitude")?;
                let omega = match (self.angular_frequency, self.frequency) {
                    (Some(w), None) => w,
                    (None, Some(f)) => 2.0 * std::f64::consts::PI * f,
                    _ => {
                        return Err(
                            "kind = \"sine\" needs exactly one of angular_frequency, frequency"
                                .into(),
                        )
                    }
                };
                SignalKind::Sine {
                    amplitude: self.amplitude.expect("checked"),
                    angular_frequency: omega,
                    phase: self.phase.unwrap_or(0.0)
                        + std::f64::consts::PI * self.phase_pi.unwrap_or(0.0),
                    offset: self.offset.unwrap_or(0.0),
                    derivative: self.derivative.unwrap_or(0),
                }
            }
            "multisine" => {
                need(self.amplitudes.is_some(), "amplitudes")?;
                need(self.angular_frequencies.is_some(), "angular_frequencies")?;
                let a = self.amplitudes.as_deref().expect("checked");
                let w = self.angular_frequencies.as_deref().expect("checked");
                let n = a.len();
                let zeros = vec![0.0; n];
                let p = self.phases.as_deref().unwrap_or(&zeros);
                let ppi = self.phases_pi.as_deref().unwrap_or(&zeros);
                if n == 0 || w.len() != n || p.len() != n || ppi.len() != n {
                    return Err(format!(
                        "kind = \"multisine\" needs amplitudes, angular_frequencies (and phases, \
                         phases_pi if given) of the same non-zero length; got {n}, {}, {}, {}",
                        w.len(),
                        p.len(),
                        ppi.len()
                    ));
                }
                if let Some(x) = a
                    .iter()
                    .chain(w)
                    .chain(p)
                    .chain(ppi)
                    .find(|x| !x.is_finite())
                {
                    return Err(format!("kind = \"multisine\": {x} is not finite"));
                }
                SignalKind::MultiSine {
                    terms: (0..n)
                        .map(|i| (a[i], w[i], p[i] + std::f64::consts::PI * ppi[i]))
                        .collect(),
                    offset: self.offset.unwrap_or(0.0),
                    derivative: self.derivative.unwrap_or(0),
                }
            }
            _ => {
                need(self.file.is_some(), "file")?;
                need(self.column.is_some(), "column")?;
                SignalKind::Table {
                    file: self.file.clone().expect("checked"),
                    column: self.column.clone().expect("checked"),
                    interpolation: self.interpolation.unwrap_or_default(),
                }
            }
        })
    }
}

/// Interpolation of a table.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Interpolation {
    /// Piecewise linear.
    #[default]
    Linear,
    /// Zero-order hold: the value of the last row at or before t.
    Step,
}

/// What a source or signal produces.
#[derive(Clone, Debug)]
pub enum SignalKind {
    /// A constant of any type.
    Constant {
        /// The value.
        value: toml::Value,
    },
    /// `offset + amplitude sin(omega t + phase)`, or its `derivative`-th time
    /// derivative `amplitude omega^n sin(omega t + phase + n pi/2)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency omega in rad/s.
        angular_frequency: f64,
        /// Phase in rad.
        phase: f64,
        /// Offset (dropped in derivatives).
        offset: f64,
        /// Order of the time derivative.
        derivative: u32,
    },
    /// `offset + sum_i a_i sin(w_i t + p_i)`, or its `derivative`-th time derivative:
    /// a multisine, the usual excitation for identification (its acceleration is not
    /// a linear function of its position, unlike a single sine's).
    MultiSine {
        /// (amplitude, angular frequency in rad/s, phase in rad) of each term.
        terms: Vec<(f64, f64, f64)>,
        /// Offset (dropped in derivatives).
        offset: f64,
        /// Order of the time derivative.
        derivative: u32,
    },
    /// A column of a CSV file with a header row and time in the first column.
    Table {
        /// The CSV file, relative to the scenario file.
        file: String,
        /// The column name.
        column: String,
        /// Interpolation between rows (outside the table the end values hold).
        interpolation: Interpolation,
    },
}

/// The window a metric is computed over.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum After {
    /// From this time on.
    Time(f64),
    /// From the value of this (settle_time) metric of the same run on.
    Metric(String),
    /// From the latest of these on.
    Latest(Vec<After>),
}

/// A metric over recorded signals.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricSpec {
    /// Key in summary.json (unique across the scenario).
    pub name: String,
    /// What is computed.
    pub kind: MetricKind,
    /// Signal (or, for torque estimates, the estimate).
    pub signal: String,
    /// Reference (or the true value) for the error metrics.
    pub reference: Option<String>,
    /// Only samples at or after this time / settling time.
    pub after: Option<After>,
    /// settle_time: the band |signal - reference| <= band.
    pub band: Option<f64>,
    /// settle_time: the band as a fraction of max |reference| (instead of `band`).
    pub band_fraction: Option<f64>,
    /// settle_time: leave out the windows after jumps of the reference (see
    /// `jump_threshold`, `jump_window`).
    pub outside_jumps: Option<bool>,
    /// rel_err_percentile: the percentile in [0, 100].
    pub percentile: Option<f64>,
    /// rel_err_percentile: only samples with |reference| >= min_fraction * max |reference|.
    pub min_fraction: Option<f64>,
    /// nrmse_outside_jumps, jump_count: a jump is a change of the reference larger than
    /// this between two consecutive samples (default 1.0, in the reference's unit).
    pub jump_threshold: Option<f64>,
    /// nrmse_outside_jumps: seconds left out after each jump (default 0.3).
    pub jump_window: Option<f64>,
}

impl MetricSpec {
    /// The recorded columns it reads: its signal, then its reference if any.
    pub fn columns(&self) -> impl Iterator<Item = &String> {
        std::iter::once(&self.signal).chain(self.reference.iter())
    }
}

/// Kinds of metrics (see `metrics` for the exact definitions).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MetricKind {
    /// sqrt(mean((signal - reference)^2)).
    RmsError,
    /// max |signal - reference|.
    MaxAbsError,
    /// Earliest time after which |signal - reference| <= band holds to the end.
    SettleTime,
    /// RMS(reference - signal) / RMS(reference).
    Nrmse,
    /// Percentile of |(reference - signal) / reference| where |reference| is large enough.
    RelErrPercentile,
    /// sqrt(mean(signal^2)).
    Rms,
    /// max |signal|.
    MaxAbs,
    /// Value at the last sample.
    Final,
    /// `nrmse` leaving out `jump_window` seconds after each jump of the reference.
    NrmseOutsideJumps,
    /// Number of jumps of the reference (changes larger than `jump_threshold` between
    /// consecutive samples) in the window.
    JumpCount,
    /// sum |signal| / (sum |signal| + sum |reference|): the signal's share of the work
    /// of two torques (e.g. `human_effort_share`).
    AbsShare,
}

/// A figure.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureSpec {
    /// File stem of the SVG and PNG.
    pub name: String,
    /// Title drawn above the plot.
    pub title: String,
    /// Label of the y axis.
    pub y_label: String,
    /// Label of the x axis (default "time (s)").
    pub x_label: Option<String>,
    /// Fixed y range (points outside it are left out); default: fitted to the data.
    pub y_range: Option<[f64; 2]>,
    /// Fixed time range (points outside it are left out, so a zoom keeps every
    /// sample of its window); default: the whole run.
    pub x_range: Option<[f64; 2]>,
    /// The curves.
    pub series: Vec<SeriesSpec>,
    /// Vertical marks where a recorded signal jumps (for the torque figures: where the
    /// muscle paths leave or meet their wrap cylinders).
    pub mark_jumps: Option<JumpMarks>,
}

/// Where to draw jump marks: the samples at which `signal` of `run` changes by more
/// than `threshold` from one sample to the next.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JumpMarks {
    /// Run.
    pub run: String,
    /// Recorded column.
    pub signal: String,
    /// Smallest change between consecutive samples that counts as a jump.
    pub threshold: f64,
    /// Legend text.
    pub label: String,
}

/// One curve of a figure.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesSpec {
    /// Run it comes from.
    pub run: String,
    /// Recorded column to draw.
    pub signal: String,
    /// If given, draw 100 (reference - signal) / reference instead, in percent.
    pub relative_error_to: Option<String>,
    /// With `relative_error_to`: leave out samples where |reference| is below this
    /// fraction of its maximum (the ratio is meaningless near zero crossings).
    pub min_fraction: Option<f64>,
    /// Only from this time on.
    pub after: Option<f64>,
    /// Legend text.
    pub label: String,
}

impl Scenario {
    /// Reads and parses a scenario file, merging the file it `extends` (if any).
    /// Malformed TOML or an unknown key is an error giving line and column.
    /// An `.ssp` archive is read as the scenario of its system (see [`crate::ssp::import`]).
    pub fn load(path: &Path) -> Result<Self> {
        if is_ssp(path) {
            return Self::from_table(crate::ssp::scenario_table(path)?, path);
        }
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses scenario text; `path` is used for messages, relative paths and `extends`.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let spanned = |e: toml::de::Error, text: &str, path: &Path| {
            let message = match e.span() {
                Some(span) => {
                    let (line, col) = line_col(text, span.start);
                    format!("line {line}, column {col}: {}", e.message())
                }
                None => e.message().to_owned(),
            };
            Error::Scenario {
                path: path.to_owned(),
                message,
            }
        };
        let base_dir = path
            .parent()
            .map(Path::to_owned)
            .unwrap_or_else(|| PathBuf::from("."));
        let table: toml::Table = toml::from_str(text).map_err(|e| spanned(e, text, path))?;
        refuse_sweep(&table, path)?;
        let mut s: Scenario = match table.get("extends") {
            None => toml::from_str(text).map_err(|e| spanned(e, text, path))?,
            Some(base) => {
                let merged = merged_with_bases(table.clone(), base, &base_dir, path, &mut vec![])?;
                refuse_sweep(&merged, path)?;
                merged
                    .try_into()
                    .map_err(|e: toml::de::Error| Error::Scenario {
                        path: path.to_owned(),
                        message: format!("{} (after merging what it extends)", e.message()),
                    })?
            }
        };
        s.base_dir = base_dir;
        s.file = path.to_owned();
        if s.name.is_none() {
            s.name = path.file_stem().map(|n| n.to_string_lossy().into_owned());
        }
        s.check_names().map_err(|message| Error::Scenario {
            path: path.to_owned(),
            message,
        })?;
        Ok(s)
    }

    /// The table of a scenario file already read (`table`, from `path`) with what it
    /// `extends` merged in, as [`Scenario::parse`] merges it: for a sweep, which sets
    /// values in that table before making each case's scenario ([`Scenario::from_table`]).
    pub fn merged_table(table: toml::Table, path: &Path) -> Result<toml::Table> {
        let base_dir = path
            .parent()
            .map(Path::to_owned)
            .unwrap_or_else(|| PathBuf::from("."));
        match table.get("extends").cloned() {
            None => Ok(table),
            Some(base) => merged_with_bases(table, &base, &base_dir, path, &mut vec![]),
        }
    }

    /// A scenario from a merged table (see [`Scenario::merged_table`]); `path` is the
    /// file it stands for (messages, relative paths, default name).
    pub fn from_table(table: toml::Table, path: &Path) -> Result<Self> {
        // (`Sweep::parse` takes its [sweep] out before it builds the scenario.)
        refuse_sweep(&table, path)?;
        let mut s: Scenario = table
            .try_into()
            .map_err(|e: toml::de::Error| Error::Scenario {
                path: path.to_owned(),
                message: e.message().to_owned(),
            })?;
        s.base_dir = path
            .parent()
            .map(Path::to_owned)
            .unwrap_or_else(|| PathBuf::from("."));
        s.file = path.to_owned();
        if s.name.is_none() {
            s.name = path.file_stem().map(|n| n.to_string_lossy().into_owned());
        }
        s.check_names().map_err(|message| Error::Scenario {
            path: path.to_owned(),
            message,
        })?;
        Ok(s)
    }

    /// The names that become file names in the output folder (run names: `<run>.csv`;
    /// figure names: `<figure>.svg`, `<figure>.png`) are safe file names (see
    /// [`check_file_name`]) and unique, so no run or figure writes outside the output
    /// folder, to a hidden file, or over another's file.
    fn check_names(&self) -> std::result::Result<(), String> {
        let mut runs = std::collections::BTreeSet::new();
        for r in &self.run {
            check_file_name(&r.name).map_err(|m| format!("run name = {:?}: {m}", r.name))?;
            if !runs.insert(r.name.as_str()) {
                return Err(format!("run name = {:?}: two runs have this name", r.name));
            }
        }
        let mut figures = std::collections::BTreeSet::new();
        for f in &self.figure {
            check_file_name(&f.name).map_err(|m| format!("figure name = {:?}: {m}", f.name))?;
            if !figures.insert(f.name.as_str()) {
                return Err(format!(
                    "figure name = {:?}: two figures have this name",
                    f.name
                ));
            }
        }
        Ok(())
    }

    /// Resolves a path written in the scenario: environment expansion, then relative
    /// to the scenario's folder.
    pub fn resolve_path(&self, p: &str) -> Result<PathBuf> {
        let expanded = expand_env(p).map_err(|message| Error::Invalid {
            context: format!("{}: path {p:?}", self.file.display()),
            message,
        })?;
        let pb = PathBuf::from(expanded);
        Ok(if pb.is_absolute() {
            pb
        } else {
            self.base_dir.join(pb)
        })
    }
}

/// Longest name (in bytes) that becomes a file name: with its extension it stays far
/// below the 255 bytes most file systems allow for one path component.
pub const MAX_FILE_NAME_BYTES: usize = 128;

/// Checks that `name` can be used as a file stem inside the output folder: not empty,
/// at most [`MAX_FILE_NAME_BYTES`] bytes, no leading `.` (hidden files, `..`), and no
/// path separator (`/`, `\`), NUL or other control character, nor any of `:*?"<>|`,
/// which some file systems refuse.
pub fn check_file_name(name: &str) -> std::result::Result<(), String> {
    if name.is_empty() {
        return Err("an empty name would make a hidden file; give a name".into());
    }
    if name.len() > MAX_FILE_NAME_BYTES {
        return Err(format!(
            "the name is {} bytes long; at most {MAX_FILE_NAME_BYTES} are allowed",
            name.len()
        ));
    }
    if name.starts_with('.') {
        return Err("a name may not start with '.' (it becomes a file name)".into());
    }
    if let Some(c) = name.chars().find(|c| {
        c.is_control() || matches!(c, '/' | '\\' | ':' | '*' | '?' | '"' | '<' | '>' | '|')
    }) {
        return Err(format!(
            "the name contains {c:?}; it becomes a file name, so path separators, \
             control characters and :*?\"<>| are not allowed"
        ));
    }
    if name.trim() != name {
        return Err("a name may not start or end with white space".into());
    }
    Ok(())
}

impl Scenario {
    /// How the path `p` written in the scenario was resolved, for messages: what was
    /// written, what `${VAR}` expansion gave, and the folder a relative path was joined
    /// to (the scenario file's).
    pub fn explain_path(&self, p: &str) -> String {
        let mut s = format!("path = {p:?}");
        match expand_env(p) {
            Ok(e) if e != p => s += &format!(", expanded to {e:?}"),
            Ok(_) => {}
            Err(m) => return s + &format!(" ({m})"),
        }
        if let Ok(e) = expand_env(p) {
            if Path::new(&e).is_relative() {
                let folder = self
                    .base_dir
                    .canonicalize()
                    .unwrap_or_else(|_| self.base_dir.clone());
                s += &format!(
                    ", relative to the folder of the scenario file {}: {}",
                    self.file.display(),
                    folder.display()
                );
            }
        }
        s
    }
}

/// `over` merged onto the scenario named by its `extends` (recursively); `seen`
/// holds the chain, so a cycle is an error rather than a stack overflow.
fn merged_with_bases(
    mut over: toml::Table,
    base: &toml::Value,
    dir: &Path,
    path: &Path,
    seen: &mut Vec<PathBuf>,
) -> Result<toml::Table> {
    let bad = |message: String| Error::Scenario {
        path: path.to_owned(),
        message,
    };
    let toml::Value::String(base) = base else {
        return Err(bad(format!("extends = {base} must be a file name")));
    };
    let base_path = dir.join(base);
    let canonical = base_path
        .canonicalize()
        .map_err(|e| Error::io(&base_path, e))?;
    if seen.contains(&canonical) || path.canonicalize().ok().as_ref() == Some(&canonical) {
        return Err(bad(format!("extends {base:?} makes a cycle")));
    }
    seen.push(canonical.clone());
    if is_ssp(&base_path) {
        // The system of an SSP archive: what `over` adds to its run (named after the
        // system) merges into that run, key by key, instead of replacing the runs.
        let mut base_table = crate::ssp::scenario_table(&base_path)?;
        over.remove("extends");
        let over_runs = over.remove("run");
        merge_tables(&mut base_table, over);
        if let Some(toml::Value::Array(over_runs)) = over_runs {
            let Some(toml::Value::Array(runs)) = base_table.get_mut("run") else {
                unreachable!("an SSP scenario table has its run");
            };
            for r in over_runs {
                let same = match &r {
                    toml::Value::Table(t) => runs
                        .iter_mut()
                        .find(|b| b.get("name").is_some() && b.get("name") == t.get("name")),
                    _ => None,
                };
                match (same, r) {
                    (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
                    (_, r) => runs.push(r),
                }
            }
        }
        return Ok(base_table);
    }
    let text = std::fs::read_to_string(&base_path).map_err(|e| Error::io(&base_path, e))?;
    let mut base_table: toml::Table = toml::from_str(&text).map_err(|e| {
        Scenario::parse(&text, &base_path)
            .err()
            .unwrap_or_else(|| bad(e.message().to_owned()))
    })?;
    if let Some(next) = base_table.remove("extends") {
        let base_dir = base_path.parent().unwrap_or(dir).to_owned();
        base_table = merged_with_bases(base_table, &next, &base_dir, &base_path, seen)?;
    }
    // The base's relative paths are relative to the base's folder: from another folder,
    // they are made absolute here, before this file's keys (relative to its own folder)
    // are merged over them.
    if let Some(base_folder) = canonical.parent() {
        if dir.canonicalize().ok().as_deref() != Some(base_folder) {
            anchor_paths(&mut base_table, base_folder);
        }
    }
    over.remove("extends");
    merge_tables(&mut base_table, over);
    Ok(base_table)
}

/// Makes the relative paths of a scenario table absolute, joined to `folder`: the FMUs'
/// `path` (after `${VAR}` expansion; a path whose expansion fails is left for
/// [`Scenario::resolve_path`] to report) and the `file` of every table source and
/// signal, shared or of a run.
fn anchor_paths(table: &mut toml::Table, folder: &Path) {
    let anchor = |v: &mut toml::Value, expand: bool| {
        if let toml::Value::String(p) = v {
            let expanded = if expand {
                match expand_env(p) {
                    Ok(e) => e,
                    Err(_) => return,
                }
            } else {
                p.clone()
            };
            if Path::new(&expanded).is_relative() {
                *p = folder.join(expanded).to_string_lossy().into_owned();
            }
        }
    };
    let files = |v: Option<&mut toml::Value>| {
        for item in v.and_then(toml::Value::as_array_mut).into_iter().flatten() {
            if let Some(f) = item.as_table_mut().and_then(|t| t.get_mut("file")) {
                anchor(f, false);
            }
        }
    };
    if let Some(fmus) = table.get_mut("fmu").and_then(toml::Value::as_table_mut) {
        for (_, fmu) in fmus.iter_mut() {
            if let Some(p) = fmu.as_table_mut().and_then(|t| t.get_mut("path")) {
                anchor(p, true);
            }
        }
    }
    files(table.get_mut("source"));
    for run in table
        .get_mut("run")
        .and_then(toml::Value::as_array_mut)
        .into_iter()
        .flatten()
    {
        if let Some(run) = run.as_table_mut() {
            files(run.get_mut("source"));
            files(run.get_mut("signal"));
        }
    }
}

/// True for an `.ssp` archive's path.
fn is_ssp(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp"))
}

/// Merges `over` into `base`: tables key by key, anything else replaced.
fn merge_tables(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// A scenario has no `[sweep]`: a file with one (or extending one) is a sweep file,
/// which `orchestrator sweep` runs; said instead of serde's "unknown field".
fn refuse_sweep(table: &toml::Table, path: &Path) -> Result<()> {
    if table.contains_key("sweep") {
        return Err(Error::Scenario {
            path: path.to_owned(),
            message: "a [sweep] table: this is a sweep file (or extends one); run it with \
                      `orchestrator sweep`"
                .into(),
        });
    }
    Ok(())
}

/// 1-based line and column of byte offset `pos`.
fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let before = &text[..pos.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Expands `${VAR}` and `${VAR:-default}` (default used when VAR is unset or empty).
pub fn expand_env(s: &str) -> std::result::Result<String, String> {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find("${") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 2..];
        let end = after
            .find('}')
            .ok_or_else(|| "unterminated ${...}".to_owned())?;
        let inner = &after[..end];
        let (var, default) = match inner.find(":-") {
            Some(j) => (&inner[..j], Some(&inner[j + 2..])),
            None => (inner, None),
        };
        match (std::env::var(var).ok().filter(|v| !v.is_empty()), default) {
            (Some(v), _) => out.push_str(&v),
            (None, Some(d)) => out.push_str(d),
            (None, None) => return Err(format!("environment variable {var} is not set")),
        }
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Flattens nested tables into dotted names: `{a = {b = 1}}` gives `("a.b", 1)`.
pub fn flatten_values(map: &BTreeMap<String, toml::Value>) -> Vec<(String, toml::Value)> {
    fn walk(prefix: &str, v: &toml::Value, out: &mut Vec<(String, toml::Value)>) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    walk(&format!("{prefix}.{k}"), v, out);
                }
            }
            v => out.push((prefix.to_owned(), v.clone())),
        }
    }
    let mut out = Vec::new();
    for (k, v) in map {
        walk(k, v, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn malformed_toml_reports_line_and_column() {
        let text = "[experiment]\nstart = 0.0\nstop = = 2\n";
        let e = Scenario::parse(text, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3, column"), "{e}");
    }

    #[test]
    fn unknown_keys_are_rejected_with_position() {
        let text = "[fmu.a]\npath = \"a.fmu\"\nparamters = {}\n[[run]]\nname = \"r\"\n";
        let e = Scenario::parse(text, Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("paramters") && e.contains("line 3"), "{e}");
    }

    #[test]
    fn extends_merges_tables_and_replaces_arrays() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("base.toml"),
            "name = \"base\"\n[experiment]\nstop = 2.0\nstep = 0.1\n\
             [fmu.a]\npath = \"a.fmu\"\nparameters = { x = 1.0, y = 2.0 }\n\
             [[run]]\nname = \"r\"\n",
        )
        .unwrap();
        let child = dir.path().join("child.toml");
        std::fs::write(
            &child,
            "extends = \"base.toml\"\nname = \"child\"\n[experiment]\nstop = 4.0\n\
             [fmu.a]\nparameters = { y = 3.0 }\n",
        )
        .unwrap();
        let s = Scenario::load(&child).unwrap();
        assert_eq!(s.name.as_deref(), Some("child"));
        assert_eq!(
            (s.experiment.stop, s.experiment.step),
            (Some(4.0), Some(0.1))
        );
        let p = &s.fmu["a"].parameters;
        assert_eq!(
            (p["x"].as_float(), p["y"].as_float()),
            (Some(1.0), Some(3.0))
        );
        assert_eq!(s.fmu["a"].path, "a.fmu");
        assert_eq!(s.run.len(), 1);
        // A cycle is refused, and a misspelt key of the child is still an error.
        std::fs::write(dir.path().join("base.toml"), "extends = \"child.toml\"\n").unwrap();
        let e = Scenario::load(&child).unwrap_err().to_string();
        assert!(e.contains("cycle"), "{e}");
        std::fs::write(&child, "extends = \"other.toml\"\n").unwrap();
        assert!(Scenario::load(&child).is_err());
    }

    #[test]
    fn env_expansion() {
        std::env::remove_var("EXO_SURELY_UNSET");
        assert_eq!(
            expand_env("${EXO_SURELY_UNSET:-tgt}/fmu").unwrap(),
            "tgt/fmu"
        );
        assert!(expand_env("${EXO_SURELY_UNSET}/x").is_err());
        assert_eq!(expand_env("plain").unwrap(), "plain");
    }

    #[test]
    fn nested_parameters_flatten_to_dotted_names() {
        let t: BTreeMap<String, toml::Value> =
            toml::from_str("excitation = { BIClong = 0.5 }\n\"F0[1]\" = -3.0").unwrap();
        let f = flatten_values(&t);
        assert!(f.iter().any(|(k, _)| k == "excitation.BIClong"));
        assert!(f.iter().any(|(k, _)| k == "F0[1]"));
    }
}
