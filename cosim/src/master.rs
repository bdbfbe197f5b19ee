//! The co-simulation master: a fixed communication step on an integer time grid,
//! Jacobi or Gauss-Seidel exchange, batched get/set per FMU and type.
//!
//! The algorithm, for a run of `n` steps of size `h` from `t0`:
//!
//! 1. For each instance: `fmi2Instantiate`, `fmi2SetupExperiment(t0, stop)`, then the
//!    scenario's parameters and start values (one `fmi2Set*` call per type).
//! 2. `fmi2EnterInitializationMode` for all, then *exchange at t0* repeatedly until
//!    the connected outputs stop changing (a fixed point, at most
//!    `init_max_iterations` exchanges; a relative change below `init_tolerance`
//!    counts as converged), then `fmi2ExitInitializationMode` for all.
//! 3. Exchange at t0 and record the row of t0.
//! 4. For k = 0 .. n-1: `fmi2DoStep(t_k, t_{k+1} - t_k)` for every instance, exchange
//!    at t_{k+1}, record the row of t_{k+1}. Here t_k = t0 + k h is computed from k,
//!    never accumulated.
//!
//! *Exchange at t*:
//! - Gauss-Seidel: for each instance in the exchange order, set its inputs whose
//!   values are already known at t (sources, and outputs of instances earlier in the
//!   order), then read its outputs. Finally set the remaining inputs (those fed by
//!   instances at or after it in the order). With the order derived from the direct
//!   feedthrough (`plan::derive_order`), those late inputs feed no output at the same
//!   instant, so every value recorded at t is consistent.
//! - Jacobi: read every instance's outputs, then set every input.
//!
//! A call answering fmi2Discard, fmi2Error or fmi2Fatal stops the run with an error
//! naming the instance, the function, the time and what the FMU logged; the CSV keeps
//! every completed row. Then `fmi2Terminate` is called on every instance still in a
//! state that allows it (not after fmi2Error or fmi2Fatal, which the standard forbids)
//! and `fmi2FreeInstance` on every instance except one that answered fmi2Fatal (after
//! which the standard allows no call at all).
//!
//! All value buffers are built before the first step; the step loop does not allocate
//! (strings reuse their buffers' capacity). Each exchanged Real is checked for NaN.
//!
//! Layout, for a short step loop: the values read from all instances live in one
//! store per type, each instance's get batch a contiguous range of it, so a connection
//! is one indexed copy from the store into the input's set batch. Constant sources are
//! written into their set batches once, before the first exchange; only the other
//! Real sources are evaluated at each exchange. The exchange itself is a list of
//! operations (set or get one instance) fixed before the first step.

use std::collections::HashMap;
use std::ops::Range;
use std::sync::Arc;

use fmi2_sys::{fmi2Boolean, fmi2False, fmi2Status, fmi2True};

use crate::error::{Error, Result};
use crate::guard;
use crate::log::LogSink;
use crate::plan::{Column, RunPlan, VarRef};
use crate::record::{Destination, Sink};
use crate::scenario::Algorithm;
use crate::signal::{Signal, Value};
use crate::table::Table;
use fmi2_host::Fmu;
use fmi2_host::{current_call, Instance, StringScratch};
use fmi2_schema::model_description::{ModelDescription, VarType};
use fmi2_schema::units::Conversion;

/// True for a status that stops the run: anything but fmi2OK (0) and fmi2Warning (1).
#[inline(always)]
fn bad(st: fmi2Status) -> bool {
    // One unsigned comparison; a negative (out-of-range) status is bad too.
    st.0 as u32 > fmi2Status::Warning.0 as u32
}

/// The values read from all instances, one store per FMI type.
#[derive(Debug, Default)]
struct Stores {
    real: Vec<f64>,
    int: Vec<i32>,
    boolean: Vec<fmi2Boolean>,
    string: Vec<Vec<u8>>,
}

/// One instance's get batch of one type: its value references are read into the
/// type's store from index `start` on.
#[derive(Debug, Default)]
struct GetList {
    vr: Vec<u32>,
    start: usize,
}

impl GetList {
    fn range(&self) -> Range<usize> {
        self.start..self.start + self.vr.len()
    }
}

/// One instance's get batches, one per type.
#[derive(Debug, Default)]
struct Gets {
    real: GetList,
    int: GetList,
    boolean: GetList,
    string: GetList,
}

impl Gets {
    fn is_empty(&self) -> bool {
        self.real.vr.is_empty()
            && self.int.vr.is_empty()
            && self.boolean.vr.is_empty()
            && self.string.vr.is_empty()
    }
}

/// One instance's inputs of one type, set with one call.
#[derive(Debug, Default)]
struct SetList<T> {
    vr: Vec<u32>,
    val: Vec<T>,
    /// (position in `val`, index in the type's store) of each connected input.
    copy: Vec<(usize, usize)>,
}

impl<T: Default> SetList<T> {
    fn push(&mut self, vr: u32) -> usize {
        self.vr.push(vr);
        self.val.push(T::default());
        self.vr.len() - 1
    }
}

/// A connected Real output checked for NaN after each get: a NaN must not travel on to
/// the next FMU.
#[derive(Debug)]
struct NanWatch {
    /// Its index in the Real store.
    index: usize,
    /// Its variable's name, for the error.
    variable: String,
}

/// A set batch of one instance: one call per non-empty type.
#[derive(Debug, Default)]
struct Sets {
    real: SetList<f64>,
    int: SetList<i32>,
    boolean: SetList<fmi2Boolean>,
    string: SetList<Vec<u8>>,
    /// (position in `real.val`, source index) of the Real sources evaluated at each
    /// exchange (constants are written into `val` once).
    real_sources: Vec<(usize, usize)>,
    /// (position in `real.val`, index in the Real store, conversion) of the Real
    /// connections between different units; kept apart so plain copies stay copies.
    real_converted: Vec<(usize, usize, Conversion)>,
}

impl Sets {
    fn is_empty(&self) -> bool {
        self.real.vr.is_empty()
            && self.int.vr.is_empty()
            && self.boolean.vr.is_empty()
            && self.string.vr.is_empty()
    }
}

/// One operation of an exchange.
#[derive(Clone, Copy, Debug)]
enum Op {
    /// Fill and send the forward (`late == false`) or late set batch of an instance.
    Set { inst: usize, late: bool },
    /// Read an instance's get batches and check its connected Reals for NaN.
    Get(usize),
}

/// Where a recorded column's value comes from.
#[derive(Clone, Copy, Debug)]
enum Col {
    /// Index in the Real store.
    Real(usize),
    /// Index in the Integer store.
    Integer(usize),
    /// Index in the Boolean store.
    Boolean(usize),
    /// Index in the String store.
    String(usize),
    /// The value Real source k gave at this exchange.
    Source(usize),
    /// A Real connected input between different units: its source's value converted.
    Converted(usize, Conversion),
    /// A constant Integer source.
    ConstInteger(i32),
    /// A constant Boolean source.
    ConstBoolean(bool),
    /// A constant String source (index in `const_strings`).
    ConstString(usize),
    /// Master signal k, evaluated for the row.
    Signal(usize),
}

/// Health of an instance, deciding what may still be called on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Health {
    /// Instantiated or in initialization mode: fmi2Terminate is not allowed yet (FMI
    /// 2.0 section 4.2.4), only fmi2FreeInstance.
    Instantiated,
    /// Initialized (fmi2ExitInitializationMode done): stepping.
    Ok,
    /// Answered fmi2Error (or fmi2Discard/fmi2Pending, treated as failures): free only.
    Failed,
    /// Answered fmi2Fatal: no call at all.
    Fatal,
    /// fmi2Terminate done.
    Terminated,
}

/// Sends a set batch (one call per non-empty type); returns the first failing status
/// and the function that answered it.
#[inline(always)]
fn send(
    inst: &Instance,
    b: &Sets,
    scratch: &mut StringScratch,
) -> Option<(fmi2Status, &'static str)> {
    if !b.real.vr.is_empty() {
        let st = inst.set_real(&b.real.vr, &b.real.val);
        if bad(st) {
            return Some((st, "fmi2SetReal"));
        }
    }
    if !b.int.vr.is_empty() {
        let st = inst.set_integer(&b.int.vr, &b.int.val);
        if bad(st) {
            return Some((st, "fmi2SetInteger"));
        }
    }
    if !b.boolean.vr.is_empty() {
        let st = inst.set_boolean(&b.boolean.vr, &b.boolean.val);
        if bad(st) {
            return Some((st, "fmi2SetBoolean"));
        }
    }
    if !b.string.vr.is_empty() {
        let st = inst.set_string(&b.string.vr, &b.string.val, scratch);
        if bad(st) {
            return Some((st, "fmi2SetString"));
        }
    }
    None
}

/// Statistics of a finished run.
#[derive(Clone, Debug)]
pub struct RunStats {
    /// Communication steps done.
    pub steps: u64,
    /// Rows written (steps + 1).
    pub rows: u64,
    /// The rows, when they were recorded into memory ([`Destination::Memory`]).
    pub table: Option<Table>,
    /// Exchanges made by the initialization fixed point.
    pub init_iterations: usize,
}

/// A run in progress. Dropping it without [`Simulation::finish`] terminates the
/// healthy instances and frees all but those that answered fmi2Fatal; the CSV keeps
/// every completed row.
pub struct Simulation {
    plan: RunPlan,
    /// This thread's call record, which holds the time of the calls (the instances hold
    /// it too; a simulation, like them, stays on the thread that made it).
    record: current_call::Holder,
    insts: Vec<Instance>,
    health: Vec<Health>,
    stores: Stores,
    gets: Vec<Gets>,
    fwd: Vec<Sets>,
    back: Vec<Sets>,
    /// The exchange, in order.
    ops: Vec<Op>,
    /// Per instance: the Reals it feeds connections with, checked for NaN after each
    /// get.
    nan_watch: Vec<Vec<NanWatch>>,
    /// The outputs that feed connections, compared between exchanges by the
    /// initialization's fixed point.
    feeds: Vec<Feed>,
    sources: Vec<Signal>,
    /// What each source gave at the last exchange (Real sources).
    source_values: Vec<f64>,
    signals: Vec<Signal>,
    columns: Vec<Col>,
    /// Per recorded column: the time of its first NaN, once one was recorded (a NaN in
    /// a connected output ends the run; in one that is only recorded it is data, and
    /// the run says so: [`Simulation::nan_columns`]).
    first_nan: Vec<Option<f64>>,
    const_strings: Vec<Vec<u8>>,
    rec: Sink,
    scratch: StringScratch,
    log: Arc<LogSink>,
    k: u64,
    init_iterations: usize,
    finished: bool,
    ended_early: Option<EarlyEnd>,
}

/// An FMU ended the simulation before its stop time: its fmi2DoStep answered
/// fmi2Discard and fmi2GetBooleanStatus(fmi2Terminated) reported true.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EarlyEnd {
    /// The instance that asked.
    pub instance: String,
    /// Start of the step it could not take (the last recorded row).
    pub time: f64,
    /// Its fmi2LastSuccessfulTime (fmi2GetRealStatus).
    pub last_successful_time: f64,
}

fn to_fmi_bool(b: bool) -> fmi2Boolean {
    if b {
        fmi2True
    } else {
        fmi2False
    }
}

/// Which store a variable of exchange type `ty` lives in, and its index there.
type StoreRef = (VarType, usize);

/// An output that feeds connections: where its value is stored (one place per output,
/// the stores being shared by every instance), and the connections it feeds as written
/// in the scenario (named when the initialization does not converge).
#[derive(Clone, Debug)]
struct Feed {
    store: StoreRef,
    connections: String,
}

/// Where every value the master gets lives: one batch of gets per instance
/// (connection sources and recorded variables, each once, in that order), each batch a
/// range of its type's store.
struct Layout<'a> {
    mds: &'a [ModelDescription],
    gets: Vec<Gets>,
    stores: Stores,
    /// Each gotten variable's position within its instance's batch of its type.
    local: HashMap<VarRef, usize>,
}

impl<'a> Layout<'a> {
    fn new(plan: &RunPlan, mds: &'a [ModelDescription]) -> Self {
        let mut layout = Layout {
            mds,
            gets: (0..plan.instances.len()).map(|_| Gets::default()).collect(),
            stores: Stores::default(),
            local: HashMap::new(),
        };
        for c in &plan.connections {
            layout.add_get(c.from);
        }
        for (_, col) in &plan.columns {
            if let Column::Var(r) = *col {
                if source_of(plan, r).is_none() && connection_to(plan, r).is_none() {
                    layout.add_get(r);
                }
            }
        }
        // Each batch's range in its type's store.
        let st = &mut layout.stores;
        for g in &mut layout.gets {
            g.real.start = st.real.len();
            st.real.resize(g.real.range().end, 0.0);
            g.int.start = st.int.len();
            st.int.resize(g.int.range().end, 0);
            g.boolean.start = st.boolean.len();
            st.boolean.resize(g.boolean.range().end, fmi2False);
            g.string.start = st.string.len();
            st.string.resize_with(g.string.range().end, Vec::new);
        }
        layout
    }

    fn var(&self, r: VarRef) -> &'a fmi2_schema::model_description::Variable {
        &self.mds[r.instance].variables[r.var]
    }

    fn add_get(&mut self, r: VarRef) {
        if self.local.contains_key(&r) {
            return;
        }
        let v = self.var(r);
        let g = &mut self.gets[r.instance];
        let list = match v.var_type.exchange_type() {
            VarType::Real => &mut g.real,
            VarType::Integer => &mut g.int,
            VarType::Boolean => &mut g.boolean,
            _ => &mut g.string,
        };
        list.vr.push(v.value_reference);
        self.local.insert(r, list.vr.len() - 1);
    }

    /// The store of a gotten variable.
    fn store(&self, r: VarRef) -> StoreRef {
        let ty = self.var(r).var_type.exchange_type();
        let g = &self.gets[r.instance];
        let start = match ty {
            VarType::Real => g.real.start,
            VarType::Integer => g.int.start,
            VarType::Boolean => g.boolean.start,
            _ => g.string.start,
        };
        (ty, start + self.local[&r])
    }
}

/// The source driving input `r`, if any.
fn source_of(plan: &RunPlan, r: VarRef) -> Option<usize> {
    plan.sources.iter().position(|s| s.to == r)
}

/// The connection ending at input `r`, if any.
fn connection_to(plan: &RunPlan, r: VarRef) -> Option<&crate::plan::ConnectionPlan> {
    plan.connections.iter().find(|c| c.to == r)
}

/// The sets of every instance: before its step's gets (`fwd`) and, under Gauss-Seidel,
/// after every get for inputs fed by an instance at or after it in the order (`back`).
struct Wiring {
    fwd: Vec<Sets>,
    back: Vec<Sets>,
    /// Per instance: the Reals it feeds connections with, checked for NaN after each get.
    nan_watch: Vec<Vec<NanWatch>>,
    feeds: Vec<Feed>,
}

/// Wires each connection from its output's store to its input's set.
fn wire_connections(plan: &RunPlan, layout: &Layout<'_>) -> Wiring {
    let n = plan.instances.len();
    let mut w = Wiring {
        fwd: (0..n).map(|_| Sets::default()).collect(),
        back: (0..n).map(|_| Sets::default()).collect(),
        nan_watch: (0..n).map(|_| Vec::new()).collect(),
        feeds: Vec::new(),
    };
    let pos = |i: usize| {
        plan.order
            .iter()
            .position(|&o| o == i)
            .expect("order covers all")
    };
    for c in &plan.connections {
        let (ty, idx) = layout.store(c.from);
        let watch = &mut w.nan_watch[c.from.instance];
        if ty == VarType::Real && !watch.iter().any(|x| x.index == idx) {
            watch.push(NanWatch {
                index: idx,
                variable: layout.var(c.from).name.clone(),
            });
        }
        match w.feeds.iter_mut().find(|f| f.store == (ty, idx)) {
            Some(f) => f.connections = format!("{}, {}", f.connections, c.text),
            None => w.feeds.push(Feed {
                store: (ty, idx),
                connections: c.text.clone(),
            }),
        }
        // Gauss-Seidel: an input fed by an instance at or after its own in the
        // order is set after all outputs are read.
        let late =
            plan.algorithm == Algorithm::GaussSeidel && pos(c.from.instance) >= pos(c.to.instance);
        let b = if late {
            &mut w.back[c.to.instance]
        } else {
            &mut w.fwd[c.to.instance]
        };
        let vr = layout.var(c.to).value_reference;
        match ty {
            VarType::Real => {
                let j = b.real.push(vr);
                match c.conversion {
                    Some(u) => b.real_converted.push((j, idx, u)),
                    None => b.real.copy.push((j, idx)),
                }
            }
            VarType::Integer => {
                let j = b.int.push(vr);
                b.int.copy.push((j, idx));
            }
            VarType::Boolean => {
                let j = b.boolean.push(vr);
                b.boolean.copy.push((j, idx));
            }
            _ => {
                let j = b.string.push(vr);
                b.string.copy.push((j, idx));
            }
        }
    }
    w
}

/// Wires each source to its input's set (before the instance's gets): a constant is
/// written once, a Real signal is evaluated at every exchange. Returns the signals and
/// what each Real one gives at the start.
fn wire_sources(
    plan: &RunPlan,
    layout: &Layout<'_>,
    fwd: &mut [Sets],
) -> Result<(Vec<Signal>, Vec<f64>)> {
    let sources: Vec<Signal> = plan.sources.iter().map(|s| s.signal.clone()).collect();
    let mut source_values = vec![f64::NAN; sources.len()];
    for (k, src) in plan.sources.iter().enumerate() {
        let v = layout.var(src.to);
        let b = &mut fwd[src.to.instance];
        let mismatch = || Error::Invalid {
            context: format!("run {:?}: source for {}", plan.name, v.name),
            message: format!("a {} input needs a constant {0} value", v.var_type),
        };
        match (v.var_type.exchange_type(), &src.signal) {
            (VarType::Real, Signal::Constant(_)) => {
                // The same value at every t: written once.
                let j = b.real.push(v.value_reference);
                let x = sources[k].clone().real_at(plan.start);
                b.real.val[j] = x;
                source_values[k] = x;
            }
            (VarType::Real, _) => {
                let j = b.real.push(v.value_reference);
                b.real_sources.push((j, k));
            }
            (VarType::Integer, Signal::Constant(Value::Integer(i))) => {
                let j = b.int.push(v.value_reference);
                b.int.val[j] = *i;
            }
            (VarType::Boolean, Signal::Constant(Value::Boolean(x))) => {
                let j = b.boolean.push(v.value_reference);
                b.boolean.val[j] = to_fmi_bool(*x);
            }
            (VarType::String, Signal::Constant(Value::String(s))) => {
                let j = b.string.push(v.value_reference);
                b.string.val[j] = s.as_bytes().to_vec();
            }
            _ => return Err(mismatch()),
        }
    }
    Ok((sources, source_values))
}

/// Where each recorded column's value comes from, and the constant strings they write.
fn record_columns(
    plan: &RunPlan,
    layout: &Layout<'_>,
    sources: &[Signal],
) -> (Vec<Col>, Vec<Vec<u8>>) {
    let mut columns = Vec::new();
    let mut const_strings = Vec::new();
    let stored = |(ty, i): StoreRef| match ty {
        VarType::Real => Col::Real(i),
        VarType::Integer => Col::Integer(i),
        VarType::Boolean => Col::Boolean(i),
        _ => Col::String(i),
    };
    for (_, col) in &plan.columns {
        columns.push(match *col {
            Column::Signal(k) => Col::Signal(k),
            Column::Var(r) => {
                if let Some(k) = source_of(plan, r) {
                    match &sources[k] {
                        Signal::Constant(Value::Integer(i)) => Col::ConstInteger(*i),
                        Signal::Constant(Value::Boolean(b)) => Col::ConstBoolean(*b),
                        Signal::Constant(Value::String(s)) => {
                            const_strings.push(s.as_bytes().to_vec());
                            Col::ConstString(const_strings.len() - 1)
                        }
                        _ => Col::Source(k),
                    }
                } else if let Some(c) = connection_to(plan, r) {
                    // A connected input holds the value of its source (converted by
                    // the same expression as the value set).
                    match c.conversion {
                        Some(u) => Col::Converted(layout.store(c.from).1, u),
                        None => stored(layout.store(c.from)),
                    }
                } else {
                    stored(layout.store(r))
                }
            }
        });
    }
    (columns, const_strings)
}

/// The exchange as a list of operations: Gauss-Seidel sets and gets each instance in
/// the order, then sets the late inputs; Jacobi gets every instance, then sets.
fn exchange_ops(plan: &RunPlan, gets: &[Gets], fwd: &[Sets], back: &[Sets]) -> Vec<Op> {
    let mut ops = Vec::new();
    let set = |inst: usize, late: bool| Op::Set { inst, late };
    match plan.algorithm {
        Algorithm::GaussSeidel => {
            for &s in &plan.order {
                if !fwd[s].is_empty() {
                    ops.push(set(s, false));
                }
                if !gets[s].is_empty() {
                    ops.push(Op::Get(s));
                }
            }
            for &s in &plan.order {
                if !back[s].is_empty() {
                    ops.push(set(s, true));
                }
            }
        }
        Algorithm::Jacobi => {
            for &s in &plan.order {
                if !gets[s].is_empty() {
                    ops.push(Op::Get(s));
                }
            }
            for &s in &plan.order {
                if !fwd[s].is_empty() {
                    ops.push(set(s, false));
                }
            }
        }
    }
    ops
}

impl Simulation {
    /// Instantiates every instance of `plan` (step 1 of the algorithm) and prepares
    /// all buffers; `fmus[i]` is the loaded FMU of `plan.instances[i]`; the rows go to
    /// `to`, a CSV path or a table in memory.
    pub fn new<'a>(
        plan: &RunPlan,
        fmus: &mut [Fmu],
        log: Arc<LogSink>,
        to: impl Into<Destination<'a>>,
    ) -> Result<Self> {
        let n = plan.instances.len();
        let mds: Vec<ModelDescription> = fmus.iter().map(|f| f.model_description.clone()).collect();
        let layout = Layout::new(plan, &mds);
        let mut wiring = wire_connections(plan, &layout);
        let (sources, source_values) = wire_sources(plan, &layout, &mut wiring.fwd)?;
        let (columns, const_strings) = record_columns(plan, &layout, &sources);
        let ops = exchange_ops(plan, &layout.gets, &wiring.fwd, &wiring.back);
        let Layout { gets, stores, .. } = layout;
        let Wiring {
            fwd,
            back,
            nan_watch,
            feeds,
        } = wiring;

        let names: Vec<String> = plan.columns.iter().map(|(n, _)| n.clone()).collect();
        let rec = Sink::open(to.into(), &names, plan.steps.saturating_add(1))?;

        let mut sim = Simulation {
            plan: plan.clone(),
            record: current_call::hold(),
            insts: Vec::with_capacity(n),
            health: Vec::with_capacity(n),
            stores,
            gets,
            fwd,
            back,
            ops,
            nan_watch,
            feeds,
            sources,
            source_values,
            signals: plan.signals.iter().map(|(_, s)| s.clone()).collect(),
            first_nan: vec![None; columns.len()],
            columns,
            const_strings,
            rec,
            scratch: StringScratch::default(),
            log,
            k: 0,
            init_iterations: 0,
            finished: false,
            ended_early: None,
        };

        sim.instantiate(fmus, &mds)?;
        Ok(sim)
    }

    /// Step 1 of the algorithm: instantiates every instance (its GUID checked against
    /// the scenario's pin), sets up its experiment and applies its settings.
    fn instantiate(&mut self, fmus: &mut [Fmu], mds: &[ModelDescription]) -> Result<()> {
        let (start, stop) = (self.plan.start, self.plan.time(self.plan.steps));
        for i in 0..self.plan.instances.len() {
            // A copy of this instance's plan (a few values), as the calls below borrow
            // the simulation mutably.
            let ip = self.plan.instances[i].clone();
            let fmu = &mut fmus[i];
            let lib = fmu.load()?;
            let md = &fmu.model_description;
            if let Some(pin) = &ip.guid {
                if *pin != md.guid {
                    return Err(Error::GuidMismatch {
                        instance: ip.name.clone(),
                        path: fmu.path.clone(),
                        expected: pin.clone(),
                        found: md.guid.clone(),
                    });
                }
            }
            let inst = Instance::instantiate(
                lib,
                &ip.name,
                &md.guid,
                &fmu.resource_uri(),
                false,
                ip.logging,
                self.log.clone(),
            )?;
            self.insts.push(inst);
            self.health.push(Health::Instantiated);
            let st = self.insts[i].setup_experiment(ip.tolerance, start, Some(stop));
            self.check(i, st, "fmi2SetupExperiment", start)?;
            self.apply_settings(i, &ip.settings, &mds[i].variables)?;
        }
        Ok(())
    }

    /// Sets parameters and start values: one call per type.
    fn apply_settings(
        &mut self,
        i: usize,
        settings: &[(usize, Value)],
        vars: &[fmi2_schema::model_description::Variable],
    ) -> Result<()> {
        let mut b = Sets::default();
        for (v, value) in settings {
            let vr = vars[*v].value_reference;
            match value {
                Value::Real(x) => {
                    let j = b.real.push(vr);
                    b.real.val[j] = *x;
                }
                Value::Integer(x) => {
                    let j = b.int.push(vr);
                    b.int.val[j] = *x;
                }
                Value::Boolean(x) => {
                    let j = b.boolean.push(vr);
                    b.boolean.val[j] = to_fmi_bool(*x);
                }
                Value::String(s) => {
                    let j = b.string.push(vr);
                    b.string.val[j] = s.as_bytes().to_vec();
                }
            }
        }
        match send(&self.insts[i], &b, &mut self.scratch) {
            None => Ok(()),
            Some((st, f)) => Err(self.failure(i, st, f, self.plan.start)),
        }
    }

    /// Turns a non-OK status into an error naming instance, function and time, with
    /// what the FMU logged; records the instance's health.
    #[inline(always)]
    fn check(&mut self, i: usize, st: fmi2Status, function: &'static str, time: f64) -> Result<()> {
        if bad(st) {
            Err(self.failure(i, st, function, time))
        } else {
            Ok(())
        }
    }

    #[cold]
    #[inline(never)]
    fn failure(&mut self, i: usize, st: fmi2Status, function: &'static str, time: f64) -> Error {
        if st == fmi2Status::Fatal {
            self.health[i] = Health::Fatal;
            self.insts[i].mark_fatal();
        } else if st != fmi2Status::Discard {
            // Error, Pending (never requested) or an out-of-range value.
            self.health[i] = Health::Failed;
        }
        Error::FmuStatus {
            instance: self.plan.instances[i].name.clone(),
            function,
            time,
            status: st.name().into_owned(),
            log: self.log.recent(&self.plan.instances[i].name),
        }
    }

    #[cold]
    #[inline(never)]
    fn not_a_number(&self, s: usize, watch: &NanWatch, t: f64) -> Error {
        Error::NotANumber {
            instance: self.plan.instances[s].name.clone(),
            variable: watch.variable.clone(),
            time: t,
        }
    }

    /// Reads the get batches of instance `s` (one call per type) and checks the
    /// connected Reals for NaN.
    #[inline]
    fn get_outputs(&mut self, s: usize, t: f64) -> Result<()> {
        let g = &self.gets[s];
        let inst = &self.insts[s];
        let st = &mut self.stores;
        if !g.real.vr.is_empty() {
            let r = inst.get_real(&g.real.vr, &mut st.real[g.real.range()]);
            if bad(r) {
                return Err(self.failure(s, r, "fmi2GetReal", t));
            }
        }
        if !g.int.vr.is_empty() {
            let r = inst.get_integer(&g.int.vr, &mut st.int[g.int.range()]);
            if bad(r) {
                return Err(self.failure(s, r, "fmi2GetInteger", t));
            }
        }
        if !g.boolean.vr.is_empty() {
            let r = inst.get_boolean(&g.boolean.vr, &mut st.boolean[g.boolean.range()]);
            if bad(r) {
                return Err(self.failure(s, r, "fmi2GetBoolean", t));
            }
        }
        if !g.string.vr.is_empty() {
            let r = inst.get_string(
                &g.string.vr,
                &mut st.string[g.string.range()],
                &mut self.scratch,
            );
            if bad(r) {
                return Err(self.failure(s, r, "fmi2GetString", t));
            }
        }
        for w in &self.nan_watch[s] {
            if self.stores.real[w.index].is_nan() {
                return Err(self.not_a_number(s, w, t));
            }
        }
        Ok(())
    }

    /// Fills the forward (`late == false`) or late set batch of instance `s` at time
    /// `t` and sends it.
    #[inline]
    fn set_inputs(&mut self, s: usize, late: bool, t: f64) -> Result<()> {
        let b = if late {
            &mut self.back[s]
        } else {
            &mut self.fwd[s]
        };
        let st = &self.stores;
        for &(j, i) in &b.real.copy {
            b.real.val[j] = st.real[i];
        }
        for &(j, i, u) in &b.real_converted {
            b.real.val[j] = u.apply(st.real[i]);
        }
        for &(j, k) in &b.real_sources {
            let x = self.sources[k].real_at(t);
            self.source_values[k] = x;
            b.real.val[j] = x;
        }
        for &(j, i) in &b.int.copy {
            b.int.val[j] = st.int[i];
        }
        for &(j, i) in &b.boolean.copy {
            b.boolean.val[j] = st.boolean[i];
        }
        for &(j, i) in &b.string.copy {
            let dst = &mut b.string.val[j];
            dst.clear();
            dst.extend_from_slice(&st.string[i]);
        }
        match send(&self.insts[s], b, &mut self.scratch) {
            None => Ok(()),
            Some((st, f)) => Err(self.failure(s, st, f, t)),
        }
    }

    /// One exchange at time `t` (see the module documentation).
    fn exchange(&mut self, t: f64) -> Result<()> {
        for i in 0..self.ops.len() {
            match self.ops[i] {
                Op::Set { inst, late } => self.set_inputs(inst, late, t)?,
                Op::Get(inst) => self.get_outputs(inst, t)?,
            }
        }
        Ok(())
    }

    /// The recorded columns that held NaN, each with the time of its first NaN, in
    /// column order.
    pub fn nan_columns(&self) -> Vec<(String, f64)> {
        self.first_nan
            .iter()
            .zip(&self.plan.columns)
            .filter_map(|(t, (name, _))| t.map(|t| (name.clone(), t)))
            .collect()
    }

    /// Records the row of time `t`.
    fn record(&mut self, t: f64) -> Result<()> {
        let rec = &mut self.rec;
        let st = &self.stores;
        rec.real(t)?;
        for (k, c) in self.columns.iter().enumerate() {
            match *c {
                Col::Real(i) => {
                    let x = st.real[i];
                    if x.is_nan() && self.first_nan[k].is_none() {
                        self.first_nan[k] = Some(t);
                    }
                    rec.real(x)?
                }
                Col::Integer(i) => rec.integer(st.int[i])?,
                Col::Boolean(i) => rec.boolean(st.boolean[i] != fmi2False)?,
                Col::String(i) => rec.string(&st.string[i])?,
                Col::Source(k) => rec.real(self.source_values[k])?,
                Col::Converted(i, u) => rec.real(u.apply(st.real[i]))?,
                Col::ConstInteger(i) => rec.integer(i)?,
                Col::ConstBoolean(b) => rec.boolean(b)?,
                Col::ConstString(k) => rec.string(&self.const_strings[k])?,
                Col::Signal(k) => rec.real(self.signals[k].real_at(t))?,
            }
        }
        rec.end_row()
    }

    fn snapshot(&self) -> Vec<f64> {
        // Integers, Booleans and strings are compared through a lossless image:
        // integers and booleans as f64, strings by a hash of their bytes.
        let st = &self.stores;
        self.feeds
            .iter()
            .map(|f| match f.store {
                (VarType::Real, i) => st.real[i],
                (VarType::Integer | VarType::Enumeration, i) => st.int[i] as f64,
                (VarType::Boolean, i) => st.boolean[i] as f64,
                (VarType::String, i) => {
                    use std::hash::{Hash, Hasher};
                    let mut h = std::collections::hash_map::DefaultHasher::new();
                    st.string[i].hash(&mut h);
                    h.finish() as f64
                }
            })
            .collect()
    }

    /// Steps 2 and 3 of the algorithm: initialization mode with the fixed-point
    /// exchange, then the first exchange and the row of t0.
    pub fn initialize(&mut self) -> Result<()> {
        let t0 = self.plan.start;
        self.record.set_time(t0);
        for j in 0..self.plan.order.len() {
            let s = self.plan.order[j];
            let st = self.insts[s].enter_initialization_mode();
            self.check(s, st, "fmi2EnterInitializationMode", t0)?;
        }
        let mut prev: Option<Vec<f64>> = None;
        let mut converged = false;
        let mut changing = String::new();
        for it in 1..=self.plan.init_max_iterations.max(1) {
            self.exchange(t0)?;
            self.init_iterations = it;
            let now = self.snapshot();
            if let Some(p) = &prev {
                let tol = self.plan.init_tolerance;
                let moving: Vec<usize> = (0..now.len())
                    .filter(|&i| {
                        !(now[i] == p[i]
                            || (now[i] - p[i]).abs() <= tol * now[i].abs().max(p[i].abs()))
                    })
                    .collect();
                if moving.is_empty() {
                    converged = true;
                    break;
                }
                changing = moving
                    .iter()
                    .map(|&i| {
                        format!(
                            "{} (now {}, before {})",
                            self.feeds[i].connections, now[i], p[i]
                        )
                    })
                    .collect::<Vec<_>>()
                    .join("; ");
            } else if self.feeds.is_empty() {
                converged = true;
                break;
            }
            prev = Some(now);
        }
        if !converged {
            return Err(Error::InitNotConverged {
                iterations: self.init_iterations,
                changing,
            });
        }
        for j in 0..self.plan.order.len() {
            let s = self.plan.order[j];
            let st = self.insts[s].exit_initialization_mode();
            self.check(s, st, "fmi2ExitInitializationMode", t0)?;
            self.health[s] = Health::Ok;
        }
        self.exchange(t0)?;
        self.record(t0)
    }

    /// Step 4 for one k: advances every instance by one communication step, exchanges
    /// and records. Returns false (doing nothing) once the run is complete.
    pub fn step(&mut self) -> Result<bool> {
        if self.k >= self.plan.steps {
            return Ok(false);
        }
        let t = self.plan.time(self.k);
        if let Some(signal) = guard::stop_signal() {
            return Err(Error::Interrupted { signal, time: t });
        }
        let t1 = self.plan.time(self.k + 1);
        let h = t1 - t;
        self.record.set_time(t);
        for j in 0..self.plan.order.len() {
            let s = self.plan.order[j];
            let st = self.insts[s].do_step(t, h, true);
            if bad(st) {
                if st == fmi2Status::Discard {
                    return self.discarded(s, t, t1);
                }
                return Err(self.failure(s, st, "fmi2DoStep", t));
            }
        }
        self.k += 1;
        self.record.set_time(t1);
        self.exchange(t1)?;
        self.record(t1)?;
        Ok(true)
    }

    /// fmi2DoStep of instance `s` answered fmi2Discard for the step from `t` to `t1`. If the FMU reports fmi2Terminated (it asks to end the simulation, FMI
    /// 2.0 section 4.2.3), the run ends normally at the last complete row (`Ok(false)`,
    /// [`Simulation::ended_early`] says why); otherwise it is an error naming the step.
    #[cold]
    #[inline(never)]
    fn discarded(&mut self, s: usize, t: f64, t1: f64) -> Result<bool> {
        let instance = self.plan.instances[s].name.clone();
        let (st, terminated) =
            self.insts[s].get_boolean_status(fmi2_sys::fmi2StatusKind::Terminated);
        if !bad(st) && terminated {
            let (st, last) =
                self.insts[s].get_real_status(fmi2_sys::fmi2StatusKind::LastSuccessfulTime);
            let last = if bad(st) { t } else { last };
            self.ended_early = Some(EarlyEnd {
                instance,
                time: t,
                last_successful_time: last,
            });
            // Every row up to t is recorded; nothing more is stepped.
            self.plan.steps = self.k;
            return Ok(false);
        }
        Err(Error::StepDiscarded {
            log: self.log.recent(&instance),
            instance,
            from: t,
            to: t1,
        })
    }

    /// Why the run ended before its stop time, if an FMU asked to end it.
    pub fn ended_early(&self) -> Option<&EarlyEnd> {
        self.ended_early.as_ref()
    }

    /// Steps done so far.
    pub fn steps_done(&self) -> u64 {
        self.k
    }

    /// Steps in the run.
    pub fn steps_total(&self) -> u64 {
        self.plan.steps
    }

    /// Terminates every instance (checking the answers), writes the CSV out, and frees
    /// the instances.
    pub fn finish(mut self) -> Result<RunStats> {
        self.finished = true;
        let t = self.plan.time(self.k);
        self.record.set_time(t);
        let mut first_err = None;
        for s in 0..self.insts.len() {
            if self.health[s] == Health::Ok {
                let st = self.insts[s].terminate();
                self.health[s] = Health::Terminated;
                if let Err(e) = self.check(s, st, "fmi2Terminate", t) {
                    first_err.get_or_insert(e);
                }
            }
        }
        self.rec.flush()?;
        if let Some(e) = first_err {
            return Err(e);
        }
        let rows = self.rec.rows();
        Ok(RunStats {
            steps: self.k,
            rows,
            init_iterations: self.init_iterations,
            table: self.rec.take_table(),
        })
    }
}

impl Drop for Simulation {
    fn drop(&mut self) {
        if !self.finished {
            for s in 0..self.insts.len() {
                if self.health[s] == Health::Ok {
                    // Best effort after a failure elsewhere; the first error is what the
                    // user needs to see.
                    let _ = self.insts[s].terminate();
                    self.health[s] = Health::Terminated;
                }
            }
            let _ = self.rec.flush();
        }
        // The instances are freed as they drop (fmi2FreeInstance, except after Fatal).
    }
}
