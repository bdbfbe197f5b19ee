//! Resolving a run of a scenario against the FMUs' model descriptions: every name,
//! type, causality and unit is checked here, before anything is instantiated, and the
//! result is a [`RunPlan`] of plain indices the master can execute without lookups.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::identification::Identified;
use crate::scenario::{flatten_values, Algorithm, ExperimentSpec, MetricSpec, RunSpec, Scenario};
use crate::signal::{Signal, Value};
use fmi2_schema::model_description::{
    closest, Causality, Initial, ModelDescription, VarType, Variability, Variable,
};
use fmi2_schema::units::{self, Conversion};

/// A variable of an instance of the run: indices into [`RunPlan::instances`] and into
/// that instance's model description variables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct VarRef {
    /// Instance index in the run.
    pub instance: usize,
    /// Variable index in the model description.
    pub var: usize,
}

/// One instance of the run.
#[derive(Clone, Debug)]
pub struct InstancePlan {
    /// Instance name.
    pub name: String,
    /// The FMU file or folder.
    pub path: PathBuf,
    /// GUID the scenario pins, if any.
    pub guid: Option<String>,
    /// loggingOn for fmi2Instantiate.
    pub logging: bool,
    /// Tolerance for fmi2SetupExperiment.
    pub tolerance: Option<f64>,
    /// Parameters and start values to set before initialization.
    pub settings: Vec<(usize, Value)>,
}

/// A connection from an output to an input.
#[derive(Clone, Debug)]
pub struct ConnectionPlan {
    /// The output.
    pub from: VarRef,
    /// The input.
    pub to: VarRef,
    /// The exchange type (Enumeration travels as Integer).
    pub var_type: VarType,
    /// As written in the scenario.
    pub text: String,
    /// The unit conversion of a Real connection between different units.
    pub conversion: Option<Conversion>,
}

/// A signal source driving an input.
#[derive(Clone, Debug)]
pub struct SourcePlan {
    /// The input.
    pub to: VarRef,
    /// The signal.
    pub signal: Signal,
}

/// What a CSV column holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Column {
    /// A variable of an instance.
    Var(VarRef),
    /// A master signal (index into [`RunPlan::signals`]).
    Signal(usize),
}

/// Everything the master needs to execute one run.
#[derive(Clone, Debug)]
pub struct RunPlan {
    /// Run name.
    pub name: String,
    /// Instances, in scenario order.
    pub instances: Vec<InstancePlan>,
    /// Connections.
    pub connections: Vec<ConnectionPlan>,
    /// Sources.
    pub sources: Vec<SourcePlan>,
    /// Recorded master signals, by name.
    pub signals: Vec<(String, Signal)>,
    /// Recorded columns after `time`, with their header names.
    pub columns: Vec<(String, Column)>,
    /// t0.
    pub start: f64,
    /// Communication step h.
    pub step: f64,
    /// Number of steps n: the run ends at t0 + n h.
    pub steps: u64,
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Exchange order for Gauss-Seidel (instance indices).
    pub order: Vec<usize>,
    /// Initialization fixed point: maximum exchanges.
    pub init_max_iterations: usize,
    /// Initialization fixed point: relative tolerance.
    pub init_tolerance: f64,
    /// Metrics to compute afterwards.
    pub metrics: Vec<MetricSpec>,
    /// What the plan took from elsewhere than the scenario (e.g. the stop time from
    /// the FMUs' DefaultExperiment), one sentence each, for `check` and the log.
    pub notes: Vec<String>,
}

impl RunPlan {
    /// t_k = t0 + k h, computed from the integer grid (never accumulated).
    #[inline]
    pub fn time(&self, k: u64) -> f64 {
        self.start + k as f64 * self.step
    }
}

/// The instance names a run uses, in order; each at most once.
pub fn run_instances(scenario: &Scenario, run: &RunSpec) -> Result<Vec<String>> {
    match &run.instances {
        None => Ok(scenario.fmu.keys().cloned().collect()),
        Some(list) => {
            for (k, n) in list.iter().enumerate() {
                if list[..k].contains(n) {
                    return Err(Error::Invalid {
                        context: format!("run {:?}: instances", run.name),
                        message: format!(
                            "{n:?} is listed twice; an instance takes part in a run once \
                             (declare another [fmu.NAME] for a second copy)"
                        ),
                    });
                }
                if !scenario.fmu.contains_key(n) {
                    return Err(Error::UnknownInstance {
                        context: format!("run {:?}: instances", run.name),
                        name: n.clone(),
                        suggestions: closest(n, scenario.fmu.keys().map(String::as_str)),
                    });
                }
            }
            Ok(list.clone())
        }
    }
}

/// Resolves `run` of `scenario`; `mds[i]` is the model description of the i-th name
/// returned by [`run_instances`]. Each part of the plan is its own step below, in the
/// order a reader checks a scenario: the time grid, the instances and what is set on
/// them, the connections, the sources, the named signals, the recorded columns (and the
/// metrics' references to them), the initialization's fixed point, the exchange order.
pub fn plan_run(scenario: &Scenario, run: &RunSpec, mds: &[&ModelDescription]) -> Result<RunPlan> {
    let names = run_instances(scenario, run)?;
    assert_eq!(names.len(), mds.len(), "one model description per instance");
    let cx = Names::new(&run.name, &names, mds);
    let exp = scenario.experiment.overridden_by(&run.experiment);
    let grid = plan_grid(&cx, &exp)?;
    let instances = plan_instances(&cx, scenario, run, &exp)?;
    let mut drivers = Drivers::default();
    let connections = plan_connections(&cx, run, &mut drivers)?;
    let sources = plan_sources(&cx, scenario, run, &mut drivers)?;
    let signals = plan_signals(&cx, scenario, run)?;
    let columns = plan_columns(&cx, run, &signals)?;
    check_metric_columns(&cx, run, &columns)?;
    let init = plan_init(&cx, &exp, !connections.is_empty())?;
    let algorithm = exp.algorithm.unwrap_or(Algorithm::GaussSeidel);
    let order = plan_order(&cx, &exp, algorithm, &connections)?;
    Ok(RunPlan {
        name: run.name.clone(),
        instances,
        connections,
        sources,
        signals,
        columns,
        start: grid.start,
        step: grid.step,
        steps: grid.steps,
        algorithm,
        order,
        init_max_iterations: init.max_iterations,
        init_tolerance: init.tolerance,
        metrics: run.metric.clone(),
        notes: grid.notes,
    })
}

/// The instances of a run by name, with their model descriptions: what every step of
/// [`plan_run`] resolves names against.
struct Names<'a> {
    run: &'a str,
    names: &'a [String],
    index: HashMap<&'a str, usize>,
    mds: &'a [&'a ModelDescription],
}

impl<'a> Names<'a> {
    fn new(run: &'a str, names: &'a [String], mds: &'a [&'a ModelDescription]) -> Self {
        let index = names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), i))
            .collect();
        Names {
            run,
            names,
            index,
            mds,
        }
    }

    /// `run "name": what`, the context of a message.
    fn ctx(&self, what: &str) -> String {
        format!("run {:?}: {what}", self.run)
    }

    /// The instance named `inst`, or an error with the closest names.
    fn instance(&self, inst: &str, context: &str) -> Result<usize> {
        self.index
            .get(inst)
            .copied()
            .ok_or_else(|| Error::UnknownInstance {
                context: context.to_owned(),
                name: inst.to_owned(),
                suggestions: closest(inst, self.names.iter().map(String::as_str)),
            })
    }

    /// `"instance.variable"`, with suggestions on failure.
    fn resolve(&self, text: &str, context: &str) -> Result<VarRef> {
        let (inst, var) = text.split_once('.').ok_or_else(|| Error::Invalid {
            context: context.to_owned(),
            message: format!("{text:?} is not of the form instance.variable"),
        })?;
        let (inst, var) = (inst.trim(), var.trim());
        let i = self.instance(inst, context)?;
        let v = self.mds[i]
            .index_of(var)
            .ok_or_else(|| Error::UnknownVariable {
                context: context.to_owned(),
                instance: inst.to_owned(),
                name: var.to_owned(),
                suggestions: self.mds[i].closest_names(var),
            })?;
        Ok(VarRef {
            instance: i,
            var: v,
        })
    }

    fn var(&self, r: VarRef) -> &'a Variable {
        &self.mds[r.instance].variables[r.var]
    }

    /// `instance.variable` as the messages write it.
    fn full(&self, r: VarRef) -> String {
        format!("{}.{}", self.names[r.instance], self.var(r).name)
    }
}

/// The time grid of a run.
struct Grid {
    start: f64,
    step: f64,
    steps: u64,
    /// What came from the FMUs' DefaultExperiment.
    notes: Vec<String>,
}

/// Start, stop and step from the scenario, or else from the FMUs' `<DefaultExperiment>`
/// when those that declare it agree.
fn plan_grid(cx: &Names<'_>, exp: &ExperimentSpec) -> Result<Grid> {
    let mut notes = Vec::new();
    let start = from_default_experiment(cx, &mut notes, "start", "startTime", exp.start, |d| {
        d.start_time
    })?
    .unwrap_or(0.0);
    let stop = from_default_experiment(cx, &mut notes, "stop", "stopTime", exp.stop, |d| {
        d.stop_time
    })?;
    let step = from_default_experiment(cx, &mut notes, "step", "stepSize", exp.step, |d| {
        d.step_size
    })?;
    let stop = stop.ok_or_else(|| Error::Invalid {
        context: cx.ctx("experiment"),
        message: "no stop time (set experiment.stop; no FMU declares a DefaultExperiment stopTime)"
            .into(),
    })?;
    let step = step.ok_or_else(|| Error::Invalid {
        context: cx.ctx("experiment"),
        message:
            "no communication step (set experiment.step; no FMU declares a DefaultExperiment stepSize)"
                .into(),
    })?;
    let steps = time_grid(start, stop, step).map_err(|message| Error::Invalid {
        context: cx.ctx("experiment"),
        message,
    })?;
    Ok(Grid {
        start,
        step,
        steps,
        notes,
    })
}

/// `given`, or the value the FMUs' DefaultExperiment agree on (noted), or `None`.
fn from_default_experiment(
    cx: &Names<'_>,
    notes: &mut Vec<String>,
    key: &str,
    attribute: &str,
    given: Option<f64>,
    get: fn(&fmi2_schema::model_description::DefaultExperiment) -> Option<f64>,
) -> Result<Option<f64>> {
    if given.is_some() {
        return Ok(given);
    }
    let declared: Vec<(&str, f64)> = cx
        .names
        .iter()
        .zip(cx.mds)
        .filter_map(|(n, md)| Some((n.as_str(), md.default_experiment.as_ref().and_then(get)?)))
        .collect();
    let Some(&(_, value)) = declared.first() else {
        return Ok(None);
    };
    if declared.iter().any(|&(_, v)| v != value) {
        let each: Vec<String> = declared
            .iter()
            .map(|(n, v)| format!("{n} has {attribute} = {v}"))
            .collect();
        return Err(Error::Invalid {
            context: cx.ctx("experiment"),
            message: format!(
                "no {key} in the scenario, and the FMUs' DefaultExperiment disagree: {}; \
                 set experiment.{key}",
                each.join(", ")
            ),
        });
    }
    let who: Vec<&str> = declared.iter().map(|(n, _)| *n).collect();
    notes.push(format!(
        "experiment.{key} = {value} from the DefaultExperiment {attribute} of {}",
        who.join(", ")
    ));
    Ok(Some(value))
}

/// Every instance with the parameters and start values the scenario sets on it: the
/// FMU's own `parameters`, then the run's `"instance.variable"` ones.
fn plan_instances(
    cx: &Names<'_>,
    scenario: &Scenario,
    run: &RunSpec,
    exp: &ExperimentSpec,
) -> Result<Vec<InstancePlan>> {
    let mut instances = Vec::new();
    for (i, name) in cx.names.iter().enumerate() {
        let spec = &scenario.fmu[name];
        if name.contains('.') || name.is_empty() {
            return Err(Error::Invalid {
                context: format!("fmu.{name}"),
                message: "instance names must be non-empty and contain no '.'".into(),
            });
        }
        let mut settings = Settings::default();
        for (k, v) in flatten_values(&spec.parameters) {
            settings.set(cx, i, &k, &v, format!("fmu.{name}.parameters"))?;
        }
        for (k, v) in flatten_values(&run.parameters) {
            if let Some(rest) = k.strip_prefix(&format!("{name}.")) {
                settings.set(cx, i, rest, &v, cx.ctx("parameters"))?;
            } else if !k.contains('.') || !cx.index.contains_key(k.split('.').next().unwrap_or(""))
            {
                let inst = k.split('.').next().unwrap_or("");
                return Err(Error::UnknownInstance {
                    context: cx.ctx("parameters"),
                    name: inst.to_owned(),
                    suggestions: closest(inst, cx.names.iter().map(String::as_str)),
                });
            }
        }
        let tolerance = exp.tolerance.or_else(|| {
            cx.mds[i]
                .default_experiment
                .as_ref()
                .and_then(|d| d.tolerance)
        });
        instances.push(InstancePlan {
            name: name.clone(),
            path: scenario.resolve_path(&spec.path)?,
            guid: spec.guid.clone(),
            logging: spec.logging,
            tolerance,
            settings: settings.values.into_iter().collect(),
        });
    }
    Ok(instances)
}

/// The values set on one instance before initialization, by variable index.
#[derive(Default)]
struct Settings {
    values: BTreeMap<usize, Value>,
    /// Aliases (one value reference of one type) set under two names would get two
    /// values: the variable that set each reference.
    refs: HashMap<(VarType, u32), usize>,
}

impl Settings {
    /// Sets `vname` of instance `i` to `v`, if FMI 2.0 lets a master set it and the
    /// value fits its type, range and aliases.
    fn set(
        &mut self,
        cx: &Names<'_>,
        i: usize,
        vname: &str,
        v: &toml::Value,
        context: String,
    ) -> Result<()> {
        let name = &cx.names[i];
        let r = cx.resolve(&format!("{name}.{vname}"), &context)?;
        let sv = cx.var(r);
        let full = cx.full(r);
        let bad = |message: String| Error::Causality {
            context: context.clone(),
            message,
        };
        if sv.variability == Variability::Constant {
            return Err(bad(format!("{full} is a constant and cannot be set")));
        }
        // FMI 2.0 (2.2.7, the table of fmi2SetXXX): before initialization a master
        // may set parameters and inputs, and any non-constant variable whose
        // initial is "exact" or "approx" (a start value), outputs included.
        // The attribute as written: a variable without one is judged by its
        // causality below (an output's default initial is calculated anyway).
        if sv.initial == Some(Initial::Calculated) {
            return Err(bad(format!(
                "{full} has initial=\"calculated\" and cannot be set"
            )));
        }
        let has_start_value = matches!(sv.initial, Some(Initial::Exact | Initial::Approx));
        match sv.causality {
            Causality::Parameter | Causality::Input => {}
            Causality::Independent => {
                return Err(bad(format!(
                    "{full} is the independent variable (time) and cannot be set"
                )))
            }
            _ if has_start_value => {}
            c => {
                return Err(bad(format!(
                    "{full} is {c}; only parameters and inputs can be set, and other \
                     variables with initial=\"exact\" or \"approx\""
                )))
            }
        }
        let value = Value::from_toml(v, sv.var_type).map_err(|m| Error::WrongType {
            context: context.clone(),
            message: format!("{full}: {m}"),
        })?;
        let numeric = match &value {
            Value::Real(x) => Some(*x),
            Value::Integer(n) => Some(f64::from(*n)),
            _ => None,
        };
        if let Some(why) = numeric.and_then(|x| sv.out_of_range(x)) {
            return Err(Error::Invalid {
                context: context.clone(),
                message: format!("{full} = {v}: {why}"),
            });
        }
        let key = (sv.var_type.exchange_type(), sv.value_reference);
        if let Some(&other) = self.refs.get(&key) {
            if other != r.var {
                return Err(Error::Invalid {
                    context: context.clone(),
                    message: format!(
                        "{full} and {name}.{} are aliases (valueReference {} of type {}); set only one",
                        cx.mds[i].variables[other].name, key.1, key.0
                    ),
                });
            }
        }
        self.refs.insert(key, r.var);
        self.values.insert(r.var, value);
        Ok(())
    }
}

/// Which connection or source drives each input: an input has one driver.
#[derive(Default)]
struct Drivers(HashMap<VarRef, String>);

impl Drivers {
    fn claim(&mut self, cx: &Names<'_>, to: VarRef, by: String, context: String) -> Result<()> {
        match self.0.insert(to, by) {
            Some(prev) => Err(Error::Invalid {
                context,
                message: format!("{} is already driven by {prev:?}", cx.full(to)),
            }),
            None => Ok(()),
        }
    }
}

/// The connections, each from an output to an input of the same exchange type, with
/// the unit conversion between declared units.
fn plan_connections(
    cx: &Names<'_>,
    run: &RunSpec,
    drivers: &mut Drivers,
) -> Result<Vec<ConnectionPlan>> {
    let mut connections = Vec::new();
    for text in &run.connections {
        let c = cx.ctx(&format!("connection {text:?}"));
        let (a, b) = text.split_once("->").ok_or_else(|| Error::Invalid {
            context: c.clone(),
            message: "expected \"instance.output -> instance.input\"".into(),
        })?;
        let (from, to) = (cx.resolve(a, &c)?, cx.resolve(b, &c)?);
        let (fv, tv) = (cx.var(from), cx.var(to));
        if fv.causality != Causality::Output {
            return Err(Error::Causality {
                context: c,
                message: format!(
                    "{} is {}, a connection must start at an output",
                    cx.full(from),
                    fv.causality
                ),
            });
        }
        if tv.causality != Causality::Input {
            return Err(Error::Causality {
                context: c,
                message: format!(
                    "{} is {}, a connection must end at an input",
                    cx.full(to),
                    tv.causality
                ),
            });
        }
        if fv.var_type.exchange_type() != tv.var_type.exchange_type() {
            return Err(Error::WrongType {
                context: c,
                message: format!(
                    "{} is {}, {} is {}",
                    cx.full(from),
                    fv.var_type,
                    cx.full(to),
                    tv.var_type
                ),
            });
        }
        // Units declared on both ends must agree or convert (both defined with a
        // <BaseUnit> of the same dimensions); an undeclared unit is unknown, not wrong.
        let conversion = match (&fv.unit, &tv.unit) {
            (Some(fu), Some(tu)) if fu != tu => {
                let (fm, tm) = (cx.mds[from.instance], cx.mds[to.instance]);
                Some(
                    units::conversion(fm, fu, tm, tu).map_err(|reason| Error::UnitMismatch {
                        context: c.clone(),
                        from: format!("{} has unit {fu:?}", cx.full(from)),
                        to: format!("{} has unit {tu:?}", cx.full(to)),
                        reason,
                    })?,
                )
            }
            _ => None,
        };
        drivers.claim(cx, to, text.clone(), c)?;
        connections.push(ConnectionPlan {
            from,
            to,
            var_type: fv.var_type.exchange_type(),
            text: text.clone(),
            conversion,
        });
    }
    Ok(connections)
}

/// The sources, each driving an input no connection drives.
fn plan_sources(
    cx: &Names<'_>,
    scenario: &Scenario,
    run: &RunSpec,
    drivers: &mut Drivers,
) -> Result<Vec<SourcePlan>> {
    let mut sources = Vec::new();
    for s in &run.source {
        let target = s.target.as_deref().ok_or_else(|| Error::Invalid {
            context: cx.ctx("source"),
            message: "a source needs target = \"instance.input\"".into(),
        })?;
        let c = cx.ctx(&format!("source for {target:?}"));
        if s.name.is_some() {
            return Err(Error::Invalid {
                context: c,
                message: "a source has a target, not a name (use [[run.signal]] for named signals)"
                    .into(),
            });
        }
        let to = cx.resolve(target, &c)?;
        let tv = cx.var(to);
        if tv.causality != Causality::Input {
            return Err(Error::Causality {
                context: c,
                message: format!(
                    "{} is {}, a source must drive an input",
                    cx.full(to),
                    tv.causality
                ),
            });
        }
        let kind = s.kind().map_err(|m| Error::Invalid {
            context: c.clone(),
            message: m,
        })?;
        let is_table = matches!(kind, crate::scenario::SignalKind::Table { .. });
        let signal = Signal::build(&kind, tv.var_type, &scenario.base_dir).map_err(|m| {
            if is_table && tv.var_type.exchange_type() == VarType::Real {
                // The table itself could not be read.
                Error::Invalid {
                    context: c.clone(),
                    message: m,
                }
            } else {
                Error::WrongType {
                    context: c.clone(),
                    message: format!("{}: {m}", cx.full(to)),
                }
            }
        })?;
        drivers.claim(cx, to, format!("source {target:?}"), c)?;
        sources.push(SourcePlan { to, signal });
    }
    Ok(sources)
}

/// The named signals (`[[run.signal]]`), recorded beside the variables.
fn plan_signals(
    cx: &Names<'_>,
    scenario: &Scenario,
    run: &RunSpec,
) -> Result<Vec<(String, Signal)>> {
    let mut signals = Vec::new();
    for s in &run.signal {
        let name = s.name.clone().ok_or_else(|| Error::Invalid {
            context: cx.ctx("signal"),
            message: "a signal needs name = \"...\"".into(),
        })?;
        let c = cx.ctx(&format!("signal {name:?}"));
        if s.target.is_some() || name.contains('.') || name == "time" {
            return Err(Error::Invalid {
                context: c,
                message: "a signal has a name without '.' (not \"time\") and no target".into(),
            });
        }
        let kind = s.kind().map_err(|m| Error::Invalid {
            context: c.clone(),
            message: m,
        })?;
        let signal = Signal::build(&kind, VarType::Real, &scenario.base_dir).map_err(|m| {
            Error::Invalid {
                context: c,
                message: m,
            }
        })?;
        signals.push((name, signal));
    }
    Ok(signals)
}

/// The recorded columns, each once: `record` in order (a variable, `instance.*` for
/// every output of an instance, a signal), or by default every output and every signal.
fn plan_columns(
    cx: &Names<'_>,
    run: &RunSpec,
    signals: &[(String, Signal)],
) -> Result<Vec<(String, Column)>> {
    let mut columns: Vec<(String, Column)> = Vec::new();
    fn push(name: String, col: Column, columns: &mut Vec<(String, Column)>) {
        if !columns.iter().any(|(n, _)| *n == name) {
            columns.push((name, col));
        }
    }
    let all_outputs = |i: usize, columns: &mut Vec<(String, Column)>| {
        for (v, sv) in cx.mds[i].variables.iter().enumerate() {
            if sv.causality == Causality::Output {
                let col = Column::Var(VarRef {
                    instance: i,
                    var: v,
                });
                push(format!("{}.{}", cx.names[i], sv.name), col, columns);
            }
        }
    };
    if run.record.is_empty() {
        for i in 0..cx.names.len() {
            all_outputs(i, &mut columns);
        }
        for (k, (n, _)) in signals.iter().enumerate() {
            push(n.clone(), Column::Signal(k), &mut columns);
        }
        return Ok(columns);
    }
    for r in &run.record {
        let c = cx.ctx(&format!("record {r:?}"));
        if let Some(k) = signals.iter().position(|(n, _)| n == r) {
            push(r.clone(), Column::Signal(k), &mut columns);
        } else if let Some(inst) = r.strip_suffix(".*") {
            all_outputs(cx.instance(inst, &c)?, &mut columns);
        } else if !r.contains('.') {
            return Err(Error::Invalid {
                context: c,
                message: format!(
                    "no signal {r:?}{}",
                    suggest(r, signals.iter().map(|(n, _)| n.as_str()))
                ),
            });
        } else {
            let v = cx.resolve(r, &c)?;
            push(cx.full(v), Column::Var(v), &mut columns);
        }
    }
    Ok(columns)
}

/// Every metric's signal and reference is a recorded column.
fn check_metric_columns(cx: &Names<'_>, run: &RunSpec, columns: &[(String, Column)]) -> Result<()> {
    for m in &run.metric {
        for s in m.columns() {
            if !columns.iter().any(|(n, _)| n == s) {
                return Err(Error::Invalid {
                    context: cx.ctx(&format!("metric {:?}", m.name)),
                    message: format!(
                        "{s:?} is not recorded{}",
                        suggest(s, columns.iter().map(|(n, _)| n.as_str()))
                    ),
                });
            }
        }
    }
    Ok(())
}

/// The initialization's fixed point.
struct InitPlan {
    max_iterations: usize,
    tolerance: f64,
}

/// The fixed point's bounds (convergence is seen by comparing two exchanges), and the
/// tolerance for `fmi2SetupExperiment`.
fn plan_init(cx: &Names<'_>, exp: &ExperimentSpec, connected: bool) -> Result<InitPlan> {
    let max_iterations = exp.init_max_iterations.unwrap_or(50);
    let least = if connected { 2 } else { 1 };
    if max_iterations < least {
        return Err(Error::Invalid {
            context: cx.ctx("experiment"),
            message: format!(
                "init_max_iterations = {max_iterations}: at least {least} {}",
                if least == 1 {
                    "exchange is needed"
                } else {
                    "exchanges are needed: convergence of the connected values is seen by \
                     comparing two exchanges"
                }
            ),
        });
    }
    let tolerance = exp.init_tolerance.unwrap_or(1e-12);
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(Error::Invalid {
            context: cx.ctx("experiment"),
            message: format!(
                "init_tolerance = {tolerance}: a relative change must be finite and >= 0"
            ),
        });
    }
    if let Some(t) = exp.tolerance {
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::Invalid {
                context: cx.ctx("experiment"),
                message: format!(
                    "tolerance = {t}: the tolerance for fmi2SetupExperiment must be finite and positive"
                ),
            });
        }
    }
    Ok(InitPlan {
        max_iterations,
        tolerance,
    })
}

/// The order of the calls: the scenario's `order` (every instance once), the
/// scenario's instance order under Jacobi, or for Gauss-Seidel one derived from the
/// direct feedthrough of the connections.
fn plan_order(
    cx: &Names<'_>,
    exp: &ExperimentSpec,
    algorithm: Algorithm,
    connections: &[ConnectionPlan],
) -> Result<Vec<usize>> {
    match &exp.order {
        Some(list) => {
            let mut order = Vec::new();
            for n in list {
                let i = cx.instance(n, &cx.ctx("experiment.order"))?;
                if order.contains(&i) {
                    return Err(Error::Invalid {
                        context: cx.ctx("experiment.order"),
                        message: format!("{n:?} appears twice"),
                    });
                }
                order.push(i);
            }
            if order.len() != cx.names.len() {
                let missing: Vec<&str> = (0..cx.names.len())
                    .filter(|i| !order.contains(i))
                    .map(|i| cx.names[i].as_str())
                    .collect();
                return Err(Error::Invalid {
                    context: cx.ctx("experiment.order"),
                    message: format!("missing instances {missing:?}"),
                });
            }
            Ok(order)
        }
        // Jacobi reads every output before setting any input, so each connection
        // carries one step of delay and a loop through direct feedthrough is legal:
        // the order is only that of the calls, the scenario's.
        None if algorithm == Algorithm::Jacobi => Ok((0..cx.names.len()).collect()),
        None => derive_order(cx.names, cx.mds, connections).map_err(|m| Error::Invalid {
            context: cx.ctx("Gauss-Seidel order"),
            message: m,
        }),
    }
}

/// Most communication steps a run may have. A larger count is almost surely a typo
/// (`stop = 1e30`) and would not end in any useful time; it also keeps `k h` exact
/// enough on the integer grid and the count far inside `u64`.
pub const MAX_STEPS: u64 = 1_000_000_000;

/// The number of steps n of the grid t0 + k h, k = 0..=n, from start to stop: start
/// and stop finite with start < stop, step finite and positive, stop - start a whole
/// number of steps, and n at most [`MAX_STEPS`]. Errors name the keys and values.
pub fn time_grid(start: f64, stop: f64, step: f64) -> std::result::Result<u64, String> {
    if !start.is_finite() {
        return Err(format!("start = {start} is not a finite time"));
    }
    if !stop.is_finite() {
        return Err(format!("stop = {stop} is not a finite time"));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(format!(
            "step = {step}: the communication step must be finite and positive"
        ));
    }
    if stop <= start {
        return Err(format!("stop = {stop} must be after start = {start}"));
    }
    let span = stop - start;
    let n = (span / step).round();
    if n > MAX_STEPS as f64 {
        return Err(format!(
            "stop - start = {span} in steps of {step} makes {n:e} steps, more than the \
             {MAX_STEPS} allowed (check stop and step)"
        ));
    }
    if n < 1.0 || (n * step - span).abs() > 1e-9 * span {
        return Err(format!(
            "stop - start = {span} is not a whole number of steps of {step}"
        ));
    }
    Ok(n as u64)
}

/// The run as it is executed: the scenario's shared `[[source]]`s added where the run
/// neither drives nor connects their target, and the parameters of the
/// identifications it uses (`use_identified`) set over its own `parameters`.
/// `identified` holds the results so far; `None` (for `check`) puts a placeholder 1.0
/// in place of each identified value, so names, types and causalities are still
/// checked before anything runs.
pub fn effective_run(
    scenario: &Scenario,
    run: &RunSpec,
    identified: Option<&BTreeMap<String, Identified>>,
) -> Result<RunSpec> {
    let mut out = run.clone();
    let instances = run_instances(scenario, run)?;
    let instance_of = |target: &str| target.split('.').next().unwrap_or("").trim().to_owned();
    let connected: Vec<String> = run
        .connections
        .iter()
        .filter_map(|c| c.split_once("->").map(|(_, to)| to.trim().to_owned()))
        .collect();
    for shared in &scenario.source {
        let Some(target) = shared.target.as_deref().map(str::trim) else {
            return Err(Error::Invalid {
                context: format!("{}: [[source]]", scenario.file.display()),
                message: "a source needs target = \"instance.input\"".into(),
            });
        };
        let own = run
            .source
            .iter()
            .any(|s| s.target.as_deref().map(str::trim) == Some(target));
        if instances.contains(&instance_of(target))
            && !own
            && !connected.iter().any(|c| c == target)
        {
            out.source.push(shared.clone());
        }
    }
    for name in &run.use_identified {
        let ctx = format!("run {:?}: use_identified", run.name);
        let Some(spec) = scenario.identification.iter().find(|i| &i.name == name) else {
            return Err(Error::Invalid {
                context: ctx,
                message: format!(
                    "no [[identification]] named {name:?}{}",
                    suggest(
                        name,
                        scenario.identification.iter().map(|i| i.name.as_str())
                    )
                ),
            });
        };
        let fitted_before = scenario
            .run
            .iter()
            .position(|r| r.name == spec.run)
            .zip(scenario.run.iter().position(|r| r.name == run.name))
            .is_some_and(|(a, b)| a < b);
        if !fitted_before {
            return Err(Error::Invalid {
                context: ctx,
                message: format!(
                    "identification {name:?} is fitted on run {:?}, which must come before this run",
                    spec.run
                ),
            });
        }
        for (target, quantity) in &spec.assign {
            let value = match identified {
                None => 1.0,
                Some(done) => {
                    let id = done.get(name).ok_or_else(|| Error::Invalid {
                        context: ctx.clone(),
                        message: format!("identification {name:?} has not been computed"),
                    })?;
                    id.quantity(quantity).ok_or_else(|| Error::Invalid {
                        context: ctx.clone(),
                        message: format!("unknown quantity {quantity:?}"),
                    })?
                }
            };
            out.parameters
                .insert(target.clone(), toml::Value::Float(value));
        }
    }
    Ok(out)
}

fn suggest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> String {
    let c = closest(name, candidates);
    if c.is_empty() {
        String::new()
    } else {
        format!(" (did you mean {}?)", c.join(", "))
    }
}

/// Exchange order from the connections and the FMUs' direct feedthrough: instance a
/// must come before b when a connection a.y -> b.u ends at an input u that some
/// output of b depends on at the same instant (per `<ModelStructure>`). Among
/// instances free to go, scenario order is kept. A cycle is an algebraic loop.
pub fn derive_order(
    names: &[String],
    mds: &[&ModelDescription],
    connections: &[ConnectionPlan],
) -> std::result::Result<Vec<usize>, String> {
    let n = names.len();
    let mut before = vec![Vec::<usize>::new(); n]; // before[b] = instances that must precede b
    for c in connections {
        let (a, b) = (c.from.instance, c.to.instance);
        let md = mds[b];
        let feeds_through = md
            .variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output)
            .any(|(o, _)| md.output_depends_on(o, c.to.var));
        if feeds_through && !before[b].contains(&a) {
            before[b].push(a);
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut placed = vec![false; n];
    while order.len() < n {
        let next = (0..n).find(|&b| !placed[b] && before[b].iter().all(|&a| placed[a] && a != b));
        match next {
            Some(b) => {
                placed[b] = true;
                order.push(b);
            }
            None => {
                let stuck: Vec<&str> = (0..n)
                    .filter(|&b| !placed[b])
                    .map(|b| names[b].as_str())
                    .collect();
                return Err(format!(
                    "algebraic loop through direct feedthrough among {stuck:?}; give experiment.order explicitly \
                     (accepting a one-step delay on the loop) or use algorithm = \"jacobi\""
                ));
            }
        }
    }
    Ok(order)
}
