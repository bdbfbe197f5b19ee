//! The sweep file: a scenario (usually `extends = "base.toml"` and nothing else) plus
//! a `[sweep]` table of axes, read, checked and expanded into the list of cases.
//!
//! ```toml
//! extends = "paper.toml"
//! [sweep]
//! seed = 17                     # for the random axes (required with one)
//! samples = 20                  # draws of the random axes per grid point
//! sampling = "latin_hypercube"  # or "random" (the default)
//! [[sweep.axis]]                # a grid axis: a list ...
//! name = "arm.theta_start"      # <instance>.<parameter> or a path in the scenario
//! values = [0.0, 0.2]
//! [[sweep.axis]]                # ... or a range (count points, both ends included)
//! name = "experiment.step"
//! range = { start = 0.001, stop = 0.004, count = 4 }
//! [[sweep.axis]]                # a random axis
//! name = "controller.m"
//! distribution = "truncated_normal"   # uniform: low high; normal: mean sd;
//! mean = 1.53                         # truncated_normal: mean sd low high;
//! sd = 0.2                            # log_normal: mu sigma (of ln x)
//! low = 1.0
//! high = 2.0
//! [[sweep.derived]]             # a value computed from the others
//! name = "controller.l"
//! expr = "0.21 * (controller.m / 1.53)^(1/3)"
//! [[sweep.derived]]             # or read off a table of one of them
//! name = "arm.theta_dot_start"
//! of = "arm.theta_start"
//! x = [0.0, 1.0]
//! y = [0.0, 0.5]
//! ```
//!
//! Cases: the grid axes' product (the first axis varies slowest) times `samples`
//! draws of the random axes; case `k` is grid point `k / samples`, draw `k % samples`.
//! A random axis's draw is F⁻¹(u) with u from (seed, axis, k) alone; under Latin
//! hypercube sampling each grid point's `samples` draws of an axis fall one in each of
//! `samples` equal strata of u, in an order shuffled per (seed, axis, grid point).
//!
//! `extends`: the scenario part merges as any scenario's does (`crate::scenario`). When
//! the file it extends is a sweep file too (or extends one), its `[sweep]` is kept and
//! this file's `[sweep]` merges over it:
//! - `seed`, `samples`, `sampling`, `figures` and `worst` given here replace the base's
//!   (as any value that is not a table does in a scenario's `extends`); those not given
//!   are the base's.
//! - an axis or derived value is matched by its `name` as written: one named as one of
//!   the base's replaces it, in the base's place in its list (so the order of the cases,
//!   the first axis slowest, stays the base's); one that turns a base's axis into a
//!   derived value, or the reverse, is removed from the one list and appended to the
//!   other; new names are appended. There is no removing: to hold a swept value fixed,
//!   give it one value (`values = [1.0]`).
//! - `samples`, `seed` and `sampling` written by a base are unused, not refused, when
//!   this file replaces every random axis by a list or range.
//! - a file need not have a `[sweep]` of its own: one that changes only the scenario
//!   (a shorter experiment, another FMU parameter) runs the sweep of the file it extends.
//!
//! Messages about an axis or derived value name the file and index that wrote it.
//!
//! Names: `<instance>.<parameter>` sets `fmu.<instance>.parameters.<parameter>`; a name
//! starting with `fmu.`, `experiment.` or `run.` is a path in the scenario, where
//! `run.<name>` is the run of that name (`run.assisted.experiment.step`,
//! `run.identification.parameters."arm.m"` is written `run.identification.parameters.arm.m`:
//! after `parameters` the rest is one key).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::expr::{Expr, Table};
use super::sample::{hash3, open_unit, permutation, Distribution};
use crate::error::{Error, Result};

/// The most cases a sweep may have (a typo in a grid should not start 10¹² runs).
pub const MAX_CASES: u64 = 10_000_000;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepSpec {
    seed: Option<u64>,
    samples: Option<u64>,
    sampling: Option<Sampling>,
    #[serde(default)]
    axis: Vec<AxisSpec>,
    #[serde(default)]
    derived: Vec<DerivedSpec>,
    figures: Option<Vec<String>>,
    worst: Option<usize>,
}

/// How a sweep's random axes are drawn.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// Independent draws.
    #[default]
    Random,
    /// Latin hypercube: one draw in each of `samples` strata per axis.
    LatinHypercube,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AxisSpec {
    name: String,
    values: Option<Vec<toml::Value>>,
    range: Option<RangeSpec>,
    distribution: Option<String>,
    low: Option<f64>,
    high: Option<f64>,
    mean: Option<f64>,
    sd: Option<f64>,
    mu: Option<f64>,
    sigma: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeSpec {
    start: f64,
    stop: f64,
    count: Option<u64>,
    step: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DerivedSpec {
    name: String,
    expr: Option<String>,
    of: Option<String>,
    x: Option<Vec<f64>>,
    y: Option<Vec<f64>>,
}

/// One step of a path into the scenario table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    /// A key of a table.
    Key(String),
    /// The `[[run]]` of this name.
    Run(String),
}

/// Where a swept value goes in the scenario table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Target(pub Vec<Seg>);

/// What an axis takes.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisKind {
    /// The listed values (a grid axis).
    Values(Vec<toml::Value>),
    /// Draws of a distribution (a random axis).
    Random(Distribution),
}

/// A swept value.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Its name as written (the column of the table).
    pub name: String,
    /// Where it goes.
    pub target: Target,
    /// Its values.
    pub kind: AxisKind,
}

/// How a derived value is computed.
#[derive(Clone, Debug, PartialEq)]
pub enum Rule {
    /// An expression of the earlier values.
    Expr(Expr),
    /// A table of one earlier value.
    Table(String, Table),
}

/// A value computed from the swept ones.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// Its name (the column).
    pub name: String,
    /// Where it goes.
    pub target: Target,
    /// How.
    pub rule: Rule,
}

/// One case: its index and the value of every axis then every derived value.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    /// 0-based index in the whole sweep.
    pub index: u64,
    /// Values in the order of [`Sweep::columns`].
    pub values: Vec<toml::Value>,
}

/// A sweep file read and checked.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file.
    pub file: PathBuf,
    /// Its name (`name` of the scenario part, else the file stem).
    pub name: String,
    /// The scenario table (what it extends merged in), before any case's values.
    pub table: toml::Table,
    /// The axes.
    pub axes: Vec<Axis>,
    /// The derived values.
    pub derived: Vec<Derived>,
    /// Draws per grid point (1 without random axes).
    pub samples: u64,
    /// The seed.
    pub seed: u64,
    /// How random axes are drawn.
    pub sampling: Sampling,
    /// Metrics to draw figures of (None: all).
    pub figures: Option<Vec<String>>,
    /// Worst cases listed per metric in the summary.
    pub worst: usize,
    /// Every case, in index order.
    pub cases: Vec<Case>,
}

fn invalid(file: &Path, key: impl std::fmt::Display, message: impl Into<String>) -> Error {
    Error::Invalid {
        context: format!("{}: {key}", file.display()),
        message: message.into(),
    }
}

/// Parses a name into a target against the scenario table.
fn target_of(name: &str, table: &toml::Table) -> std::result::Result<Target, String> {
    let parts: Vec<&str> = name.split('.').collect();
    if parts.len() < 2 || parts.iter().any(|p| p.is_empty()) {
        return Err(
            "expected <instance>.<parameter> or a path starting with fmu., experiment. or run."
                .into(),
        );
    }
    let instances: Vec<&String> = table
        .get("fmu")
        .and_then(toml::Value::as_table)
        .map(|t| t.keys().collect())
        .unwrap_or_default();
    let after_parameters = |rest: &[&str]| -> Vec<Seg> {
        // After `parameters` the rest is one key (a variable name may hold dots).
        let mut segs = Vec::new();
        for (i, p) in rest.iter().enumerate() {
            segs.push(Seg::Key((*p).to_owned()));
            if *p == "parameters" && i + 1 < rest.len() {
                segs.push(Seg::Key(rest[i + 1..].join(".")));
                break;
            }
        }
        segs
    };
    match parts[0] {
        "fmu" => {
            if !instances.iter().any(|i| *i == parts[1]) {
                return Err(format!(
                    "no [fmu.{}] in the scenario (instances: {})",
                    parts[1],
                    join(&instances)
                ));
            }
            if parts.len() < 4 || parts[2] != "parameters" {
                return Err(format!(
                    "under fmu.{} only parameters.<name> can be swept",
                    parts[1]
                ));
            }
            Ok(Target(after_parameters(&parts)))
        }
        "experiment" => {
            const KEYS: [&str; 5] = ["start", "stop", "step", "tolerance", "init_tolerance"];
            if parts.len() != 2 || !KEYS.contains(&parts[1]) {
                return Err(format!(
                    "experiment.{} cannot be swept (numbers that can: {})",
                    parts[1..].join("."),
                    KEYS.join(", ")
                ));
            }
            Ok(Target(
                parts.iter().map(|p| Seg::Key((*p).into())).collect(),
            ))
        }
        "run" => {
            let runs: Vec<&str> = table
                .get("run")
                .and_then(toml::Value::as_array)
                .into_iter()
                .flatten()
                .filter_map(|r| r.get("name").and_then(toml::Value::as_str))
                .collect();
            if !runs.contains(&parts[1]) {
                return Err(format!(
                    "the scenario has no run {:?} (runs: {})",
                    parts[1],
                    runs.join(", ")
                ));
            }
            if parts.len() < 3 {
                return Err(format!("run.{} names a whole run, not a value", parts[1]));
            }
            let mut segs = vec![Seg::Key("run".into()), Seg::Run(parts[1].into())];
            segs.extend(after_parameters(&parts[2..]));
            Ok(Target(segs))
        }
        inst if instances.iter().any(|i| *i == inst) => {
            let mut segs = vec![
                Seg::Key("fmu".into()),
                Seg::Key(inst.into()),
                Seg::Key("parameters".into()),
            ];
            segs.push(Seg::Key(parts[1..].join(".")));
            Ok(Target(segs))
        }
        other => Err(format!(
            "{other:?} is no FMU instance of the scenario (instances: {}) and not \
             fmu., experiment. or run.",
            join(&instances)
        )),
    }
}

fn join(v: &[&String]) -> String {
    v.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
}

/// Sets `value` at `target` in a scenario table (tables on the way created).
pub fn set(table: &mut toml::Table, target: &Target, value: toml::Value) -> Result<()> {
    let mut cur = table;
    let n = target.0.len();
    for (i, seg) in target.0.iter().enumerate() {
        let last = i + 1 == n;
        match seg {
            Seg::Key(k) if last => {
                cur.insert(k.clone(), value);
                return Ok(());
            }
            Seg::Key(k) => {
                let next = cur
                    .entry(k.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                // The run's array is found by the next segment.
                if let (toml::Value::Array(_), Some(Seg::Run(r))) = (&*next, target.0.get(i + 1)) {
                    let runs = next.as_array_mut().expect("matched");
                    let run = runs
                        .iter_mut()
                        .find(|t| t.get("name").and_then(toml::Value::as_str) == Some(r))
                        .and_then(toml::Value::as_table_mut)
                        .ok_or_else(|| Error::Invalid {
                            context: format!("sweep target run.{r}"),
                            message: "no such run".into(),
                        })?;
                    return set_rest(run, &target.0[i + 2..], value);
                }
                cur = next.as_table_mut().ok_or_else(|| Error::Invalid {
                    context: format!("sweep target {k}"),
                    message: "not a table in the scenario".into(),
                })?;
            }
            Seg::Run(_) => unreachable!("a run segment follows the key run"),
        }
    }
    Ok(())
}

fn set_rest(table: &mut toml::Table, rest: &[Seg], value: toml::Value) -> Result<()> {
    set(table, &Target(rest.to_vec()), value)
}

fn f64_of(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

impl Sweep {
    /// Reads a sweep file (errors give the line and column, or name the key).
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses sweep text; `path` anchors `extends` and relative paths. The `[sweep]`
    /// table is this file's merged onto that of the sweep file it extends (see the
    /// module documentation).
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut table = own_table(text, path)?;
        let own = own_sweep(text, &table, path)?;
        let extends = table.get("extends").cloned();
        table.remove("sweep");
        let mut table = crate::scenario::Scenario::merged_table(table, path)?;
        // What the bases' [sweep] tables became in the scenario merge (key by key,
        // arrays replaced) is not the sweep: that is merged by `inherited` below.
        table.remove("sweep");
        // The scenario part must be a scenario on its own.
        let scenario = crate::scenario::Scenario::from_table(table.clone(), path)?;
        let name = scenario.name.clone().unwrap_or_default();
        let base = match &extends {
            Some(toml::Value::String(b)) => inherited(path, b, &mut vec![])?,
            _ => None,
        };
        let layers = match (base, own) {
            (None, None) => {
                return Err(invalid(
                    path,
                    "[sweep]",
                    "a sweep file needs a [sweep] table (its own, or that of the sweep \
                     file it extends)",
                ))
            }
            (Some(b), None) => b,
            (None, Some(o)) => Layers::of(o, path),
            (Some(mut b), Some(o)) => {
                b.over(o, path);
                b
            }
        };
        let (spec, axis_origin, derived_origin, key_file) = layers.spec(path)?;
        // A key a base wrote (not this file) that only a random axis uses is unused,
        // not an error, when this file replaced every random axis by a grid.
        let own_key = |k: &str| key_file.get(k).is_none_or(|f| f == path);
        let key_path = |k: &str| key_file.get(k).map_or(path, PathBuf::as_path);
        let mut names: Vec<String> = Vec::new();
        let mut targets: Vec<Target> = Vec::new();
        let check_name = |names: &mut Vec<String>,
                          targets: &mut Vec<Target>,
                          path: &Path,
                          key: &str,
                          name: &str|
         -> Result<Target> {
            if names.iter().any(|n| n == name) {
                return Err(invalid(path, key, format!("{name:?} is swept twice")));
            }
            let t = target_of(name, &table).map_err(|m| invalid(path, key, m))?;
            if targets.contains(&t) {
                return Err(invalid(
                    path,
                    key,
                    format!("{name:?} sets the same value as another axis"),
                ));
            }
            names.push(name.to_owned());
            targets.push(t.clone());
            Ok(t)
        };
        let mut axes = Vec::new();
        for (a, (file, i)) in spec.axis.iter().zip(&axis_origin) {
            let path = file.as_path();
            let key = format!("sweep.axis[{i}] (name = {:?})", a.name);
            let target = check_name(
                &mut names,
                &mut targets,
                path,
                &format!("sweep.axis[{i}].name"),
                &a.name,
            )?;
            let kind = axis_kind(a).map_err(|(k, m)| invalid(path, format!("{key}: {k}"), m))?;
            axes.push(Axis {
                name: a.name.clone(),
                target,
                kind,
            });
        }
        if axes.is_empty() {
            return Err(invalid(
                path,
                "sweep.axis",
                "a sweep needs at least one [[sweep.axis]]",
            ));
        }
        let mut derived = Vec::new();
        for (d, (file, i)) in spec.derived.iter().zip(&derived_origin) {
            let path = file.as_path();
            let key = format!("sweep.derived[{i}] (name = {:?})", d.name);
            let target = check_name(
                &mut names,
                &mut targets,
                path,
                &format!("sweep.derived[{i}].name"),
                &d.name,
            )?;
            let known = &names[..names.len() - 1];
            let rule = match (&d.expr, &d.of, &d.x, &d.y) {
                (Some(e), None, None, None) => {
                    let e = Expr::parse(e)
                        .map_err(|m| invalid(path, format!("{key}: expr"), m.to_string()))?;
                    if let Some(n) = e
                        .names()
                        .into_iter()
                        .find(|n| !known.iter().any(|k| k == n))
                    {
                        return Err(invalid(
                            path,
                            format!("{key}: expr"),
                            format!(
                                "{n:?} is not an axis or an earlier derived value (known: {})",
                                known.join(", ")
                            ),
                        ));
                    }
                    Rule::Expr(e)
                }
                (None, Some(of), Some(x), Some(y)) => {
                    if !known.iter().any(|k| k == of) {
                        return Err(invalid(
                            path,
                            format!("{key}: of"),
                            format!(
                                "{of:?} is not an axis or an earlier derived value (known: {})",
                                known.join(", ")
                            ),
                        ));
                    }
                    let t = Table::new(x.clone(), y.clone())
                        .map_err(|m| invalid(path, format!("{key}: x, y"), m.to_string()))?;
                    Rule::Table(of.clone(), t)
                }
                _ => {
                    return Err(invalid(
                        path,
                        key,
                        "give either expr, or of with x and y (a table)",
                    ))
                }
            };
            derived.push(Derived {
                name: d.name.clone(),
                target,
                rule,
            });
        }
        let random = axes.iter().any(|a| matches!(a.kind, AxisKind::Random(_)));
        let samples = match (random, spec.samples) {
            (true, Some(0)) => {
                return Err(invalid(
                    key_path("samples"),
                    "sweep.samples",
                    "must be at least 1",
                ))
            }
            (true, Some(s)) => s,
            (true, None) => {
                return Err(invalid(
                    path,
                    "sweep.samples",
                    "random axes need samples = <draws per grid point>",
                ))
            }
            (false, Some(_)) if !own_key("samples") => 1,
            (false, Some(_)) => {
                return Err(invalid(
                    path,
                    "sweep.samples",
                    "no axis has a distribution: samples would repeat identical cases",
                ))
            }
            (false, None) => 1,
        };
        let seed = match (random, spec.seed) {
            (true, None) => {
                return Err(invalid(
                    path,
                    "sweep.seed",
                    "random axes need a seed (any integer), so the sweep can be repeated",
                ))
            }
            (_, s) => s.unwrap_or(0),
        };
        if spec.sampling.is_some() && !random && own_key("sampling") {
            return Err(invalid(
                path,
                "sweep.sampling",
                "no axis has a distribution to sample",
            ));
        }
        let mut total: u64 = samples;
        for a in &axes {
            if let AxisKind::Values(v) = &a.kind {
                total = total.saturating_mul(v.len() as u64);
            }
        }
        if total > MAX_CASES {
            return Err(invalid(
                path,
                "sweep",
                format!("{total} cases, more than the {MAX_CASES} a sweep may have"),
            ));
        }
        let mut sweep = Self {
            file: path.to_owned(),
            name,
            table,
            axes,
            derived,
            samples,
            seed,
            sampling: spec.sampling.unwrap_or_default(),
            figures: spec.figures,
            worst: spec.worst.unwrap_or(3),
            cases: Vec::new(),
        };
        // Sized once: a 10,000-case sweep keeps these for its whole run.
        let mut cases = Vec::with_capacity(total as usize);
        for k in 0..total {
            cases.push(sweep.case(k)?);
        }
        sweep.cases = cases;
        Ok(sweep)
    }

    /// Names of the swept and derived values, the table's parameter columns.
    pub fn columns(&self) -> Vec<&str> {
        self.axes
            .iter()
            .map(|a| a.name.as_str())
            .chain(self.derived.iter().map(|d| d.name.as_str()))
            .collect()
    }

    /// True when every axis is a list or range (a pure grid).
    pub fn grid_axes(&self) -> Vec<usize> {
        (0..self.axes.len())
            .filter(|&i| matches!(self.axes[i].kind, AxisKind::Values(_)))
            .collect()
    }

    fn case(&self, k: u64) -> Result<Case> {
        let (mut g, s) = (k / self.samples, k % self.samples);
        let mut values = Vec::with_capacity(self.axes.len() + self.derived.len());
        values.resize(self.axes.len(), toml::Value::Boolean(false));
        // Grid point g in mixed radix, the last grid axis fastest.
        for (i, a) in self.axes.iter().enumerate().rev() {
            if let AxisKind::Values(v) = &a.kind {
                let n = v.len() as u64;
                values[i] = v[(g % n) as usize].clone();
                g /= n;
            }
        }
        let grid_point = k / self.samples;
        for (i, a) in self.axes.iter().enumerate() {
            if let AxisKind::Random(d) = &a.kind {
                let jitter = open_unit(hash3(self.seed, i as u64, k));
                let u = match self.sampling {
                    Sampling::Random => jitter,
                    Sampling::LatinHypercube => {
                        // The permutation of strata of (axis, grid point); one per case
                        // is recomputed here, which is O(samples) per case: cheap
                        // next to a simulation.
                        let perm = permutation(
                            self.samples as usize,
                            hash3(self.seed ^ 0x4c48_5300, i as u64, grid_point),
                        );
                        (perm[s as usize] as f64 + jitter) / self.samples as f64
                    }
                };
                values[i] = toml::Value::Float(d.quantile(u));
            }
        }
        let mut names: Vec<&str> = self.axes.iter().map(|a| a.name.as_str()).collect();
        for d in &self.derived {
            let get = |n: &str| {
                names
                    .iter()
                    .position(|m| *m == n)
                    .and_then(|i| f64_of(&values[i]))
            };
            let v = match &d.rule {
                Rule::Expr(e) => e.eval(&get),
                Rule::Table(of, t) => {
                    let x = get(of).unwrap_or(f64::NAN);
                    t.at(x).map_err(|m| {
                        invalid(
                            &self.file,
                            format!("sweep.derived {:?}, case {k}", d.name),
                            m.to_string(),
                        )
                    })?
                }
            };
            if !v.is_finite() {
                return Err(invalid(
                    &self.file,
                    format!("sweep.derived {:?}, case {k}", d.name),
                    format!("the value is {v} (is every value it reads a number?)"),
                ));
            }
            values.push(toml::Value::Float(v));
            names.push(&d.name);
        }
        Ok(Case { index: k, values })
    }

    /// The scenario of one case: the sweep's table with the case's values set.
    pub fn scenario_of(&self, case: &Case) -> Result<crate::scenario::Scenario> {
        let mut table = self.table.clone();
        let targets = self
            .axes
            .iter()
            .map(|a| &a.target)
            .chain(self.derived.iter().map(|d| &d.target));
        for (t, v) in targets.zip(&case.values) {
            set(&mut table, t, v.clone())?;
        }
        crate::scenario::Scenario::from_table(table, &self.file)
    }
}

/// A TOML error of `text` (the file `path`) with its line and column.
fn spanned(text: &str, path: &Path, e: toml::de::Error) -> Error {
    let message = match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("line {line}, column {col}: {}", e.message())
        }
        None => e.message().to_owned(),
    };
    Error::Scenario {
        path: path.to_owned(),
        message,
    }
}

/// The table of a sweep file's text.
fn own_table(text: &str, path: &Path) -> Result<toml::Table> {
    toml::from_str(text).map_err(|e| spanned(text, path, e))
}

/// The file's own `[sweep]` table (None without one), checked against the format from
/// the text, so a misspelt key is reported with its line and column in its own file.
fn own_sweep(text: &str, table: &toml::Table, path: &Path) -> Result<Option<toml::Table>> {
    let Some(sweep) = table.get("sweep") else {
        return Ok(None);
    };
    #[derive(Deserialize)]
    struct Only {
        #[allow(dead_code)]
        sweep: SweepSpec,
    }
    if let Err(e) = toml::from_str::<Only>(text) {
        return Err(match spanned(text, path, e) {
            Error::Scenario { path, message } => Error::Scenario {
                path,
                message: format!("[sweep]: {message}"),
            },
            e => e,
        });
    }
    Ok(sweep.as_table().cloned())
}

/// The `[sweep]` of the file `base` that the file `path` extends, merged over what that
/// one extends in turn (None when no file of the chain has one, or the chain reaches an
/// `.ssp`, which has none). `seen` holds the chain, so a cycle is an error.
fn inherited(path: &Path, base: &str, seen: &mut Vec<PathBuf>) -> Result<Option<Layers>> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let base_path = dir.join(base);
    if base_path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ssp"))
    {
        return Ok(None);
    }
    let canonical = base_path
        .canonicalize()
        .map_err(|e| Error::io(&base_path, e))?;
    if seen.contains(&canonical) {
        return Err(invalid(path, "extends", format!("{base:?} makes a cycle")));
    }
    seen.push(canonical);
    let text = std::fs::read_to_string(&base_path).map_err(|e| Error::io(&base_path, e))?;
    let table = own_table(&text, &base_path)?;
    let own = own_sweep(&text, &table, &base_path)?;
    let below = match table.get("extends") {
        Some(toml::Value::String(next)) => inherited(&base_path, next, seen)?,
        _ => None,
    };
    Ok(match (below, own) {
        (None, None) => None,
        (Some(b), None) => Some(b),
        (None, Some(o)) => Some(Layers::of(o, &base_path)),
        (Some(mut b), Some(o)) => {
            b.over(o, &base_path);
            Some(b)
        }
    })
}

/// A `[sweep]` table merged over a chain of `extends`, each part with the file that
/// wrote it (and its index there), so messages name the file to edit.
#[derive(Debug, Default)]
struct Layers {
    /// Every key but `axis` and `derived`: the nearest file's value.
    keys: toml::Table,
    /// The file that gave each of `keys`.
    key_file: std::collections::BTreeMap<String, PathBuf>,
    /// The axes in order: each `[[sweep.axis]]` table, its file and its index there.
    axes: Vec<(toml::Value, PathBuf, usize)>,
    /// The derived values likewise.
    derived: Vec<(toml::Value, PathBuf, usize)>,
}

fn entry_name(v: &toml::Value) -> Option<&str> {
    v.get("name").and_then(toml::Value::as_str)
}

impl Layers {
    fn of(sweep: toml::Table, file: &Path) -> Self {
        let mut l = Layers::default();
        l.over(sweep, file);
        l
    }

    /// Merges the `[sweep]` of `file` (which extends what `self` holds) over it.
    fn over(&mut self, mut sweep: toml::Table, file: &Path) {
        let mut entries = |key: &str| match sweep.remove(key) {
            Some(toml::Value::Array(a)) => a,
            _ => Vec::new(), // checked by own_sweep: absent
        };
        let (axes, derived) = (entries("axis"), entries("derived"));
        for (k, v) in sweep {
            self.key_file.insert(k.clone(), file.to_owned());
            self.keys.insert(k, v);
        }
        // Replaces the entry of the same name from an earlier file (`same`: in place;
        // `other`, the other list: removed) or appends; a name this file gives twice is
        // appended again, for the check that refuses it.
        fn put(
            same: &mut Vec<(toml::Value, PathBuf, usize)>,
            other: &mut Vec<(toml::Value, PathBuf, usize)>,
            entry: (toml::Value, PathBuf, usize),
        ) {
            let name = entry_name(&entry.0).map(str::to_owned);
            let inherited = |e: &(toml::Value, PathBuf, usize)| {
                e.1 != entry.1 && name.is_some() && entry_name(&e.0) == name.as_deref()
            };
            if let Some(i) = same.iter().position(inherited) {
                same[i] = entry;
                return;
            }
            other.retain(|e| !inherited(e));
            same.push(entry);
        }
        for (i, a) in axes.into_iter().enumerate() {
            put(&mut self.axes, &mut self.derived, (a, file.to_owned(), i));
        }
        for (i, d) in derived.into_iter().enumerate() {
            put(&mut self.derived, &mut self.axes, (d, file.to_owned(), i));
        }
    }

    /// The merged spec, the (file, index) of each axis and of each derived value, and
    /// the file that gave each other key.
    #[allow(clippy::type_complexity)]
    fn spec(
        self,
        path: &Path,
    ) -> Result<(
        SweepSpec,
        Vec<(PathBuf, usize)>,
        Vec<(PathBuf, usize)>,
        std::collections::BTreeMap<String, PathBuf>,
    )> {
        let mut table = self.keys;
        let split = |v: Vec<(toml::Value, PathBuf, usize)>| {
            let origins = v
                .iter()
                .map(|(_, f, i)| (f.clone(), *i))
                .collect::<Vec<_>>();
            (v.into_iter().map(|(e, ..)| e).collect::<Vec<_>>(), origins)
        };
        let (axes, axis_origin) = split(self.axes);
        let (derived, derived_origin) = split(self.derived);
        table.insert("axis".into(), toml::Value::Array(axes));
        table.insert("derived".into(), toml::Value::Array(derived));
        // Each file's part was checked by own_sweep, so this holds; but say so if not.
        let spec: SweepSpec =
            toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| {
                    invalid(
                        path,
                        "[sweep]",
                        format!("after merging the sweep files it extends: {}", e.message()),
                    )
                })?;
        Ok((spec, axis_origin, derived_origin, self.key_file))
    }
}

fn axis_kind(a: &AxisSpec) -> std::result::Result<AxisKind, (String, String)> {
    let bad = |k: &str, m: String| Err((k.to_owned(), m));
    let given: Vec<&str> = [
        ("low", a.low.is_some()),
        ("high", a.high.is_some()),
        ("mean", a.mean.is_some()),
        ("sd", a.sd.is_some()),
        ("mu", a.mu.is_some()),
        ("sigma", a.sigma.is_some()),
    ]
    .into_iter()
    .filter_map(|(k, g)| g.then_some(k))
    .collect();
    match (&a.values, &a.range, &a.distribution) {
        (Some(v), None, None) => {
            if let Some(k) = given.first() {
                return bad(k, "only an axis with a distribution takes this".into());
            }
            if v.is_empty() {
                return bad("values", "the list is empty".into());
            }
            for x in v {
                match x {
                    toml::Value::Float(f) if !f.is_finite() => {
                        return bad("values", format!("{f} is not finite"))
                    }
                    toml::Value::Float(_)
                    | toml::Value::Integer(_)
                    | toml::Value::Boolean(_)
                    | toml::Value::String(_) => {}
                    other => {
                        return bad(
                            "values",
                            format!("{other} is not a number, boolean or string"),
                        )
                    }
                }
            }
            Ok(AxisKind::Values(v.clone()))
        }
        (None, Some(r), None) => {
            if let Some(k) = given.first() {
                return bad(k, "only an axis with a distribution takes this".into());
            }
            if !(r.start.is_finite() && r.stop.is_finite()) {
                return bad("range", "start and stop must be finite".into());
            }
            let n = match (r.count, r.step) {
                (Some(n), None) if n >= 2 => n,
                (Some(1), None) if r.start == r.stop => 1,
                (Some(n), None) => {
                    return bad(
                        "range.count",
                        format!("{n} points cannot hold start and stop"),
                    )
                }
                (None, Some(h)) if h.is_finite() && h > 0.0 && r.stop >= r.start => {
                    let n = ((r.stop - r.start) / h).round();
                    if ((r.start + n * h) - r.stop).abs() > 1e-9 * h.max(r.stop.abs()) {
                        return bad(
                            "range.step",
                            format!(
                                "{h} does not divide stop - start = {} into whole steps",
                                r.stop - r.start
                            ),
                        );
                    }
                    if n >= MAX_CASES as f64 {
                        return bad("range.step", format!("{n} steps are too many"));
                    }
                    n as u64 + 1
                }
                (None, Some(h)) => {
                    return bad(
                        "range.step",
                        format!("{h} must be finite and positive, with stop >= start"),
                    )
                }
                _ => return bad("range", "give one of count or step".into()),
            };
            if n > MAX_CASES {
                return bad("range.count", format!("{n} points are too many"));
            }
            let values = (0..n)
                .map(|i| {
                    // Both ends exact: i/(n-1) of the way, not start + i*h accumulated.
                    let x = if n == 1 || i + 1 == n {
                        r.stop
                    } else {
                        r.start + (r.stop - r.start) * (i as f64 / (n - 1) as f64)
                    };
                    toml::Value::Float(x)
                })
                .collect();
            Ok(AxisKind::Values(values))
        }
        (None, None, Some(d)) => {
            let need: &[&str] = match d.as_str() {
                "uniform" => &["low", "high"],
                "normal" => &["mean", "sd"],
                "truncated_normal" => &["mean", "sd", "low", "high"],
                "log_normal" => &["mu", "sigma"],
                other => {
                    return bad(
                        "distribution",
                        format!(
                            "{other:?} is not one of uniform, normal, truncated_normal, log_normal"
                        ),
                    )
                }
            };
            if let Some(k) = given.iter().find(|k| !need.contains(k)) {
                return bad(k, format!("{d} takes {}, not {k}", need.join(", ")));
            }
            if let Some(k) = need.iter().find(|k| !given.contains(k)) {
                return bad(k, format!("{d} needs {}", need.join(", ")));
            }
            let (low, high) = (a.low.unwrap_or(0.0), a.high.unwrap_or(0.0));
            let (mean, sd) = (a.mean.unwrap_or(0.0), a.sd.unwrap_or(1.0));
            let (mu, sigma) = (a.mu.unwrap_or(0.0), a.sigma.unwrap_or(1.0));
            for (k, v) in [
                ("low", low),
                ("high", high),
                ("mean", mean),
                ("sd", sd),
                ("mu", mu),
                ("sigma", sigma),
            ] {
                if !v.is_finite() {
                    return bad(k, format!("{v} is not finite"));
                }
            }
            if need.contains(&"low") && low >= high {
                return bad("high", format!("{high} must be above low = {low}"));
            }
            if sd <= 0.0 {
                return bad("sd", format!("{sd} must be positive"));
            }
            if sigma <= 0.0 {
                return bad("sigma", format!("{sigma} must be positive"));
            }
            Ok(AxisKind::Random(match d.as_str() {
                "uniform" => Distribution::Uniform { low, high },
                "normal" => Distribution::Normal { mean, sd },
                "truncated_normal" => {
                    let (a, b) = ((low - mean) / sd, (high - mean) / sd);
                    // Far in one tail the interval's probability underflows; such a
                    // truncation is more likely a typo than a wish.
                    if b < -30.0 || a > 30.0 {
                        return bad(
                            "low",
                            format!(
                                "[{low}, {high}] lies over 30 standard deviations from the mean"
                            ),
                        );
                    }
                    Distribution::TruncatedNormal {
                        mean,
                        sd,
                        low,
                        high,
                    }
                }
                _ => Distribution::LogNormal { mu, sigma },
            }))
        }
        (None, None, None) => bad("values", "give one of values, range or distribution".into()),
        _ => bad(
            "values",
            "give only one of values, range or distribution".into(),
        ),
    }
}
