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

use std::path::Path;
use std::sync::Arc;

use fmi2_sys::{fmi2Boolean, fmi2False, fmi2Status, fmi2True};

use crate::error::{Error, Result};
use crate::ffi::{Instance, StringScratch};
use crate::fmu::Fmu;
use crate::log::LogSink;
use crate::model_description::{ModelDescription, VarType};
use crate::plan::{Column, RunPlan, VarRef};
use crate::record::Recorder;
use crate::scenario::Algorithm;
use crate::signal::{Signal, Value};

/// Value references and values of one type, in one batch.
#[derive(Debug, Default)]
struct Typed<T> {
    vr: Vec<u32>,
    val: Vec<T>,
}

impl<T: Default> Typed<T> {
    fn push(&mut self, vr: u32) -> usize {
        self.vr.push(vr);
        self.val.push(T::default());
        self.vr.len() - 1
    }
}

/// One batch per FMI type: a single get or set call each.
#[derive(Debug, Default)]
struct Batch {
    real: Typed<f64>,
    int: Typed<i32>,
    boolean: Typed<fmi2Boolean>,
    string: Typed<Vec<u8>>,
}

/// Where a value to set comes from.
#[derive(Clone, Copy, Debug)]
enum Fill {
    /// The get buffer of `slot` at index `idx` (same type).
    Copy { slot: usize, idx: usize },
    /// Source number `idx` of the plan.
    Source(usize),
}

/// Fill rules of one set batch, parallel to its value vectors.
#[derive(Debug, Default)]
struct Fills {
    real: Vec<Fill>,
    int: Vec<Fill>,
    boolean: Vec<Fill>,
    string: Vec<Fill>,
}

/// Where a recorded column's value comes from.
#[derive(Clone, Copy, Debug)]
enum ColSrc {
    Get {
        slot: usize,
        ty: VarType,
        idx: usize,
    },
    Source(usize),
    Signal(usize),
}

/// Health of an instance, deciding what may still be called on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Health {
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
#[inline]
fn send(
    inst: &Instance,
    b: &Batch,
    scratch: &mut StringScratch,
) -> Option<(fmi2Status, &'static str)> {
    let bad = |st: fmi2Status| st != fmi2Status::OK && st != fmi2Status::Warning;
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
    /// Exchanges made by the initialization fixed point.
    pub init_iterations: usize,
}

/// A run in progress. Dropping it without [`Simulation::finish`] terminates the
/// healthy instances and frees all but those that answered fmi2Fatal; the CSV keeps
/// every completed row.
pub struct Simulation {
    plan: RunPlan,
    insts: Vec<Instance>,
    health: Vec<Health>,
    get: Vec<Batch>,
    fwd: Vec<Batch>,
    back: Vec<Batch>,
    fwd_fill: Vec<Fills>,
    back_fill: Vec<Fills>,
    /// Indices into get[slot].real that feed connections, with the variable name.
    nan_checks: Vec<Vec<(usize, String)>>,
    /// Connection sources for the initialization fixed point (slot, type, idx).
    conn_sources: Vec<(usize, VarType, usize)>,
    sources: Vec<Signal>,
    signals: Vec<Signal>,
    columns: Vec<ColSrc>,
    rec: Recorder,
    scratch: StringScratch,
    log: Arc<LogSink>,
    k: u64,
    init_iterations: usize,
    finished: bool,
}

fn to_fmi_bool(b: bool) -> fmi2Boolean {
    if b {
        fmi2True
    } else {
        fmi2False
    }
}

impl Simulation {
    /// Instantiates every instance of `plan` (step 1 of the algorithm) and prepares
    /// all buffers; `fmus[i]` is the loaded FMU of `plan.instances[i]`.
    pub fn new(plan: &RunPlan, fmus: &mut [Fmu], log: Arc<LogSink>, csv: &Path) -> Result<Self> {
        let n = plan.instances.len();
        let mds: Vec<ModelDescription> = fmus.iter().map(|f| f.model_description.clone()).collect();
        let var = |r: VarRef| &mds[r.instance].variables[r.var];

        let mut get: Vec<Batch> = (0..n).map(|_| Batch::default()).collect();
        let mut fwd: Vec<Batch> = (0..n).map(|_| Batch::default()).collect();
        let mut back: Vec<Batch> = (0..n).map(|_| Batch::default()).collect();
        let mut fwd_fill: Vec<Fills> = (0..n).map(|_| Fills::default()).collect();
        let mut back_fill: Vec<Fills> = (0..n).map(|_| Fills::default()).collect();
        let mut nan_checks: Vec<Vec<(usize, String)>> = vec![Vec::new(); n];
        let mut conn_sources = Vec::new();

        // The get batch of each instance: connection sources and recorded variables,
        // each variable once.
        let mut get_index: std::collections::HashMap<VarRef, usize> = Default::default();
        let mut add_get = |r: VarRef, get: &mut Vec<Batch>| -> usize {
            if let Some(&i) = get_index.get(&r) {
                return i;
            }
            let v = var(r);
            let b = &mut get[r.instance];
            let i = match v.var_type.exchange_type() {
                VarType::Real => b.real.push(v.value_reference),
                VarType::Integer => b.int.push(v.value_reference),
                VarType::Boolean => b.boolean.push(v.value_reference),
                _ => b.string.push(v.value_reference),
            };
            get_index.insert(r, i);
            i
        };

        let pos = |i: usize| {
            plan.order
                .iter()
                .position(|&o| o == i)
                .expect("order covers all")
        };
        let mut push_set =
            |to: VarRef, fill: Fill, late: bool, fwd: &mut Vec<Batch>, back: &mut Vec<Batch>| {
                let v = var(to);
                let (b, f) = if late {
                    (&mut back[to.instance], &mut back_fill[to.instance])
                } else {
                    (&mut fwd[to.instance], &mut fwd_fill[to.instance])
                };
                match v.var_type.exchange_type() {
                    VarType::Real => {
                        b.real.push(v.value_reference);
                        f.real.push(fill)
                    }
                    VarType::Integer => {
                        b.int.push(v.value_reference);
                        f.int.push(fill)
                    }
                    VarType::Boolean => {
                        b.boolean.push(v.value_reference);
                        f.boolean.push(fill)
                    }
                    _ => {
                        b.string.push(v.value_reference);
                        f.string.push(fill)
                    }
                }
            };

        for c in &plan.connections {
            let idx = add_get(c.from, &mut get);
            if c.var_type == VarType::Real {
                nan_checks[c.from.instance].push((idx, var(c.from).name.clone()));
            }
            if !conn_sources.contains(&(c.from.instance, c.var_type, idx)) {
                conn_sources.push((c.from.instance, c.var_type, idx));
            }
            // Gauss-Seidel: an input fed by an instance at or after its own in the
            // order is set after all outputs are read.
            let late = plan.algorithm == Algorithm::GaussSeidel
                && pos(c.from.instance) >= pos(c.to.instance);
            push_set(
                c.to,
                Fill::Copy {
                    slot: c.from.instance,
                    idx,
                },
                late,
                &mut fwd,
                &mut back,
            );
        }
        for (s, src) in plan.sources.iter().enumerate() {
            push_set(src.to, Fill::Source(s), false, &mut fwd, &mut back);
        }

        let mut columns = Vec::new();
        for (_, col) in &plan.columns {
            columns.push(match *col {
                Column::Signal(k) => ColSrc::Signal(k),
                Column::Var(r) => {
                    if let Some(s) = plan.sources.iter().position(|s| s.to == r) {
                        ColSrc::Source(s)
                    } else if let Some(c) = plan.connections.iter().find(|c| c.to == r) {
                        // A connected input holds the value of its source.
                        ColSrc::Get {
                            slot: c.from.instance,
                            ty: c.var_type,
                            idx: add_get(c.from, &mut get),
                        }
                    } else {
                        ColSrc::Get {
                            slot: r.instance,
                            ty: var(r).var_type.exchange_type(),
                            idx: add_get(r, &mut get),
                        }
                    }
                }
            });
        }

        let names: Vec<String> = plan.columns.iter().map(|(n, _)| n.clone()).collect();
        let rec = Recorder::create(csv, &names)?;

        let mut sim = Simulation {
            plan: plan.clone(),
            insts: Vec::with_capacity(n),
            health: Vec::with_capacity(n),
            get,
            fwd,
            back,
            fwd_fill,
            back_fill,
            nan_checks,
            conn_sources,
            sources: plan.sources.iter().map(|s| s.signal.clone()).collect(),
            signals: plan.signals.iter().map(|(_, s)| s.clone()).collect(),
            columns,
            rec,
            scratch: StringScratch::default(),
            log,
            k: 0,
            init_iterations: 0,
            finished: false,
        };

        let stop = plan.time(plan.steps);
        for (i, ip) in plan.instances.iter().enumerate() {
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
                sim.log.clone(),
            )?;
            sim.insts.push(inst);
            sim.health.push(Health::Ok);
            let st = sim.insts[i].setup_experiment(ip.tolerance, plan.start, Some(stop));
            sim.check(i, st, "fmi2SetupExperiment", plan.start)?;
            sim.apply_settings(i, &ip.settings, &mds[i].variables)?;
        }
        Ok(sim)
    }

    /// Sets parameters and start values: one call per type.
    fn apply_settings(
        &mut self,
        i: usize,
        settings: &[(usize, Value)],
        vars: &[crate::model_description::Variable],
    ) -> Result<()> {
        let mut b = Batch::default();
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
        self.set_batch(i, &b, self.plan.start)
    }

    fn set_batch(&mut self, i: usize, b: &Batch, t: f64) -> Result<()> {
        match send(&self.insts[i], b, &mut self.scratch) {
            None => Ok(()),
            Some((st, f)) => Err(self.failure(i, st, f, t)),
        }
    }

    /// Turns a non-OK status into an error naming instance, function and time, with
    /// what the FMU logged; records the instance's health.
    #[inline(always)]
    fn check(&mut self, i: usize, st: fmi2Status, function: &'static str, time: f64) -> Result<()> {
        if st == fmi2Status::OK || st == fmi2Status::Warning {
            Ok(())
        } else {
            Err(self.failure(i, st, function, time))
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

    /// Reads the get batch of instance `s` (one call per type) and checks the
    /// connected Reals for NaN.
    fn get_all(&mut self, s: usize, t: f64) -> Result<()> {
        let b = &mut self.get[s];
        let inst = &self.insts[s];
        let mut res = [fmi2Status::OK; 4];
        if !b.real.vr.is_empty() {
            res[0] = inst.get_real(&b.real.vr, &mut b.real.val);
        }
        if !b.int.vr.is_empty() {
            res[1] = inst.get_integer(&b.int.vr, &mut b.int.val);
        }
        if !b.boolean.vr.is_empty() {
            res[2] = inst.get_boolean(&b.boolean.vr, &mut b.boolean.val);
        }
        if !b.string.vr.is_empty() {
            res[3] = inst.get_string(&b.string.vr, &mut b.string.val, &mut self.scratch);
        }
        for (st, f) in res.into_iter().zip([
            "fmi2GetReal",
            "fmi2GetInteger",
            "fmi2GetBoolean",
            "fmi2GetString",
        ]) {
            self.check(s, st, f, t)?;
        }
        for (idx, name) in &self.nan_checks[s] {
            if self.get[s].real.val[*idx].is_nan() {
                return Err(Error::NotANumber {
                    instance: self.plan.instances[s].name.clone(),
                    variable: name.clone(),
                    time: t,
                });
            }
        }
        Ok(())
    }

    /// Fills the forward (`late == false`) or late set batch of instance `s` at time
    /// `t` and sends it.
    fn set_inputs(&mut self, s: usize, late: bool, t: f64) -> Result<()> {
        let (batch, fills) = if late {
            (&mut self.back[s], &self.back_fill[s])
        } else {
            (&mut self.fwd[s], &self.fwd_fill[s])
        };
        let get = &self.get;
        let sources = &mut self.sources;
        for (j, f) in fills.real.iter().enumerate() {
            batch.real.val[j] = match *f {
                Fill::Copy { slot, idx } => get[slot].real.val[idx],
                Fill::Source(k) => sources[k].real_at(t),
            };
        }
        for (j, f) in fills.int.iter().enumerate() {
            batch.int.val[j] = match *f {
                Fill::Copy { slot, idx } => get[slot].int.val[idx],
                Fill::Source(k) => match &sources[k] {
                    Signal::Constant(Value::Integer(i)) => *i,
                    _ => unreachable!("plan only puts Integer constants on Integer inputs"),
                },
            };
        }
        for (j, f) in fills.boolean.iter().enumerate() {
            batch.boolean.val[j] = match *f {
                Fill::Copy { slot, idx } => get[slot].boolean.val[idx],
                Fill::Source(k) => match &sources[k] {
                    Signal::Constant(Value::Boolean(b)) => to_fmi_bool(*b),
                    _ => unreachable!("plan only puts Boolean constants on Boolean inputs"),
                },
            };
        }
        for (j, f) in fills.string.iter().enumerate() {
            let dst = &mut batch.string.val[j];
            dst.clear();
            match *f {
                Fill::Copy { slot, idx } => dst.extend_from_slice(&get[slot].string.val[idx]),
                Fill::Source(k) => match &sources[k] {
                    Signal::Constant(Value::String(s)) => dst.extend_from_slice(s.as_bytes()),
                    _ => unreachable!("plan only puts String constants on String inputs"),
                },
            }
        }
        match send(&self.insts[s], batch, &mut self.scratch) {
            None => Ok(()),
            Some((st, f)) => Err(self.failure(s, st, f, t)),
        }
    }

    /// One exchange at time `t` (see the module documentation).
    fn exchange(&mut self, t: f64) -> Result<()> {
        let n = self.plan.order.len();
        match self.plan.algorithm {
            Algorithm::GaussSeidel => {
                for j in 0..n {
                    let s = self.plan.order[j];
                    self.set_inputs(s, false, t)?;
                    self.get_all(s, t)?;
                }
                for j in 0..n {
                    let s = self.plan.order[j];
                    if !self.back_fill[s].real.is_empty()
                        || !self.back_fill[s].int.is_empty()
                        || !self.back_fill[s].boolean.is_empty()
                        || !self.back_fill[s].string.is_empty()
                    {
                        self.set_inputs(s, true, t)?;
                    }
                }
            }
            Algorithm::Jacobi => {
                for j in 0..n {
                    let s = self.plan.order[j];
                    self.get_all(s, t)?;
                }
                for j in 0..n {
                    let s = self.plan.order[j];
                    self.set_inputs(s, false, t)?;
                }
            }
        }
        Ok(())
    }

    /// Writes the row of time `t`.
    fn record(&mut self, t: f64) -> Result<()> {
        self.rec.real(t)?;
        for c in 0..self.columns.len() {
            match self.columns[c] {
                ColSrc::Get { slot, ty, idx } => {
                    let b = &self.get[slot];
                    match ty {
                        VarType::Real => self.rec.real(b.real.val[idx])?,
                        VarType::Integer | VarType::Enumeration => {
                            self.rec.integer(b.int.val[idx])?
                        }
                        VarType::Boolean => self.rec.boolean(b.boolean.val[idx] != fmi2False)?,
                        VarType::String => {
                            let (rec, s) = (&mut self.rec, &self.get[slot].string.val[idx]);
                            rec.string(s)?
                        }
                    }
                }
                ColSrc::Source(k) => match &mut self.sources[k] {
                    Signal::Constant(Value::Integer(i)) => {
                        let i = *i;
                        self.rec.integer(i)?
                    }
                    Signal::Constant(Value::Boolean(b)) => {
                        let b = *b;
                        self.rec.boolean(b)?
                    }
                    Signal::Constant(Value::String(s)) => {
                        let (rec, s) = (&mut self.rec, s.as_bytes());
                        rec.string(s)?
                    }
                    sig => {
                        let x = sig.real_at(t);
                        self.rec.real(x)?
                    }
                },
                ColSrc::Signal(k) => {
                    let x = self.signals[k].real_at(t);
                    self.rec.real(x)?
                }
            }
        }
        self.rec.end_row()
    }

    fn snapshot(&self) -> Vec<f64> {
        // Integers, Booleans and strings are compared through a lossless image:
        // integers and booleans as f64, strings by a hash of their bytes.
        self.conn_sources
            .iter()
            .map(|&(s, ty, i)| match ty {
                VarType::Real => self.get[s].real.val[i],
                VarType::Integer | VarType::Enumeration => self.get[s].int.val[i] as f64,
                VarType::Boolean => self.get[s].boolean.val[i] as f64,
                VarType::String => {
                    use std::hash::{Hash, Hasher};
                    let mut h = std::collections::hash_map::DefaultHasher::new();
                    self.get[s].string.val[i].hash(&mut h);
                    h.finish() as f64
                }
            })
            .collect()
    }

    /// Steps 2 and 3 of the algorithm: initialization mode with the fixed-point
    /// exchange, then the first exchange and the row of t0.
    pub fn initialize(&mut self) -> Result<()> {
        let t0 = self.plan.start;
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
                        let (s, _, _) = self.conn_sources[i];
                        let c = self
                            .plan
                            .connections
                            .iter()
                            .find(|c| c.from.instance == s)
                            .map(|c| c.text.as_str())
                            .unwrap_or("?");
                        format!("{} (now {}, before {})", c, now[i], p[i])
                    })
                    .collect::<Vec<_>>()
                    .join("; ");
            } else if self.conn_sources.is_empty() {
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
        let t1 = self.plan.time(self.k + 1);
        let h = t1 - t;
        for j in 0..self.plan.order.len() {
            let s = self.plan.order[j];
            let st = self.insts[s].do_step(t, h, true);
            self.check(s, st, "fmi2DoStep", t)?;
        }
        self.k += 1;
        self.exchange(t1)?;
        self.record(t1)?;
        Ok(true)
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
        Ok(RunStats {
            steps: self.k,
            rows: self.rec.rows(),
            init_iterations: self.init_iterations,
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
