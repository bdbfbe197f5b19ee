//! One FMU instance, in safe Rust: the state machine check at the entry of every
//! function, the set rules, lazy output computation, steps, FMU states.
//!
//! [`crate::ffi`] turns C pointers into the slices and values these methods take; every
//! method returns the `fmi2Status` to hand back, and has already logged why when that is
//! not fmi2OK. Every fmi2Error moves the instance to the error state, every fmi2Fatal to
//! the fatal state.

use std::ffi::CString;
use std::sync::Arc;

use fmi2_sys::{fmi2Status, fmi2StatusKind, fmi2Type};

use crate::fmu_state::{self, Handle, Saved, SavedStates};
use crate::logging::{to_cstring, LogCategory, Logger};
use crate::model::{Context, Mode, Model, ModelError, Severity};
use crate::state::{Function, State};
use crate::variables::{Causality, Table, Value, VarType, Variability, Variable, Variables};

/// Relative tolerance on `currentCommunicationPoint` against the instance's time.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// One instance of model `M`.
pub struct Instance<M: Model> {
    name: String,
    guid: String,
    table: Arc<Table<M::Variables>>,
    logger: Logger,
    state: State,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    tolerance: Option<f64>,
    last_successful_time: f64,
    vars: M::Variables,
    model: M,
    dirty: bool,
    saved: SavedStates<M>,
    strings: Vec<CString>,
}

/// Why `fmi2Instantiate` refused to create an instance (the message is also logged).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum InstantiateError {
    /// The model's variable table fails its own check (a bug of the model crate).
    InvalidTable(Vec<String>),
    /// An fmuType other than fmi2CoSimulation (its raw value).
    UnsupportedType(i32),
    /// The GUID the importer passed is not this binary's.
    GuidMismatch {
        /// The GUID given.
        given: String,
        /// This FMU's.
        expected: String,
    },
    /// An empty instanceName.
    EmptyName,
}

impl std::fmt::Display for InstantiateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("fmi2Instantiate: ")?;
        match self {
            Self::InvalidTable(problems) => write!(
                f,
                "the model's variable table is invalid: {}",
                problems.join("; ")
            ),
            Self::UnsupportedType(t) => {
                let kind = if *t == fmi2Type::ModelExchange.0 {
                    "fmi2ModelExchange".to_string()
                } else {
                    format!("fmi2Type({t})")
                };
                write!(
                    f,
                    "fmuType {kind} is not supported: this FMU is fmi2CoSimulation only"
                )
            }
            Self::GuidMismatch { given, expected } => write!(
                f,
                "GUID {given:?} does not match this FMU's GUID {expected:?} (the \
                 modelDescription.xml and the binary come from different builds)"
            ),
            Self::EmptyName => f.write_str("instanceName is empty"),
        }
    }
}

impl std::error::Error for InstantiateError {}

impl<M: Model> Instance<M> {
    /// fmi2Instantiate: checks the model's table, the fmuType and the GUID; the error
    /// names what is wrong (it has also been logged).
    pub fn new(
        name: &str,
        fmu_type: fmi2Type,
        guid: &str,
        logger: Logger,
    ) -> Result<Self, InstantiateError> {
        let refuse = |e: InstantiateError| {
            logger.log(fmi2Status::Error, LogCategory::StatusError, &e.to_string());
            Err(e)
        };
        let table = M::Variables::table();
        if let Err(problems) = table.check() {
            return refuse(InstantiateError::InvalidTable(problems));
        }
        if fmu_type != fmi2Type::CoSimulation {
            return refuse(InstantiateError::UnsupportedType(fmu_type.0));
        }
        let expected = crate::guid::guid_of::<M>(&table);
        if guid != expected {
            return refuse(InstantiateError::GuidMismatch {
                given: guid.to_owned(),
                expected,
            });
        }
        if name.is_empty() {
            return refuse(InstantiateError::EmptyName);
        }
        let vars = M::Variables::default();
        let model = M::new(&vars);
        let inst = Instance {
            name: name.to_string(),
            guid: expected,
            table: Arc::new(table),
            logger,
            state: State::INSTANTIATED,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            last_successful_time: 0.0,
            vars,
            model,
            dirty: true,
            saved: SavedStates::default(),
            strings: Vec::new(),
        };
        inst.event(&format!(
            "fmi2Instantiate: instance {name:?} of {}",
            M::info().model_name
        ));
        Ok(inst)
    }

    /// Instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The logger (the master's callback).
    pub fn logger(&self) -> &Logger {
        &self.logger
    }

    /// Current state-machine state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Current time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The variables (read-only, e.g. for tests).
    pub fn variables(&self) -> &M::Variables {
        &self.vars
    }

    /// Number of FMU states held.
    pub fn saved_states(&self) -> usize {
        self.saved.len()
    }

    fn event(&self, msg: &str) {
        self.logger.log(fmi2Status::OK, LogCategory::Events, msg);
    }

    /// Logs `msg` as an error of `f` and enters the error state (fatal stays fatal).
    pub fn fail(&mut self, f: Function, msg: &str) -> fmi2Status {
        self.logger.log(
            fmi2Status::Error,
            LogCategory::StatusError,
            &format!("{}: {msg}", f.name()),
        );
        if self.state != State::FATAL {
            self.state = State::ERROR;
        }
        fmi2Status::Error
    }

    /// Logs `msg` as a discard of `f`; the state does not change.
    fn discard(&self, f: Function, msg: &str) -> fmi2Status {
        self.logger.log(
            fmi2Status::Discard,
            LogCategory::StatusDiscard,
            &format!("{}: {msg}", f.name()),
        );
        fmi2Status::Discard
    }

    fn model_failed(&mut self, f: Function, e: ModelError) -> fmi2Status {
        match e.severity {
            Severity::Discard => self.discard(f, &e.message),
            Severity::Error => self.fail(f, &e.message),
            Severity::Fatal => {
                self.logger.log(
                    fmi2Status::Fatal,
                    LogCategory::StatusFatal,
                    &format!("{}: {}", f.name(), e.message),
                );
                self.state = State::FATAL;
                fmi2Status::Fatal
            }
        }
    }

    /// A panic was caught in `f`: logged with its message; the instance enters the error
    /// state (its data may be half-updated, so only free/reset/get/FMU-state remain).
    pub fn panicked(&mut self, f: Function, message: &str) -> fmi2Status {
        self.fail(f, &format!("internal error (panic caught): {message}"))
    }

    /// The state-machine check done at the entry of every function. (The checks made
    /// at every call keep their refusals out of line, so that what runs when the call
    /// is in order inlines into the exported function.)
    #[inline]
    pub fn begin(&mut self, f: Function) -> Result<(), fmi2Status> {
        if self.state.is_in(f.allowed()) {
            Ok(())
        } else {
            Err(self.not_allowed(f))
        }
    }

    #[cold]
    #[inline(never)]
    fn not_allowed(&mut self, f: Function) -> fmi2Status {
        let msg = format!(
            "not allowed in state {} (allowed in: {})",
            self.state.name(),
            f.allowed().names()
        );
        self.fail(f, &msg)
    }

    fn mode(&self) -> Mode {
        match self.state {
            State::INSTANTIATED => Mode::Instantiated,
            State::INITIALIZATION_MODE => Mode::Initialization,
            State::TERMINATED => Mode::Terminated,
            _ => Mode::Step,
        }
    }

    fn ctx(&self, time: f64) -> Context<'_> {
        Context {
            time,
            mode: self.mode(),
            start_time: self.start_time,
            stop_time: self.stop_time,
            tolerance: self.tolerance,
            logger: &self.logger,
        }
    }

    /// Runs a hook with the variables, the model and a context at `time`.
    fn hook<R>(
        &mut self,
        time: f64,
        f: impl FnOnce(&mut M, &mut M::Variables, &Context<'_>) -> R,
    ) -> R {
        let ctx = Context {
            time,
            mode: self.mode(),
            start_time: self.start_time,
            stop_time: self.stop_time,
            tolerance: self.tolerance,
            logger: &self.logger,
        };
        f(&mut self.model, &mut self.vars, &ctx)
    }

    /// fmi2SetDebugLogging, with category names already read from C.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> fmi2Status {
        let mut cats = Vec::with_capacity(categories.len());
        for name in categories {
            match LogCategory::from_name(name) {
                Some(c) => cats.push(c),
                None => {
                    let known: Vec<&str> = LogCategory::ALL.iter().map(|c| c.name()).collect();
                    return self.fail(
                        Function::SetDebugLogging,
                        &format!(
                            "unknown log category {name:?} (known: {})",
                            known.join(", ")
                        ),
                    );
                }
            }
        }
        self.logger.set_categories(on, &cats);
        fmi2Status::OK
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> fmi2Status {
        let f = Function::SetupExperiment;
        if !start_time.is_finite() {
            return self.fail(f, &format!("startTime must be finite, got {start_time}"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.fail(
                    f,
                    &format!(
                        "stopTime {stop} must be finite and not before startTime {start_time}"
                    ),
                );
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.fail(
                    f,
                    &format!("tolerance must be positive and finite, got {tol}"),
                );
            }
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.tolerance = tolerance;
        self.time = start_time;
        self.last_successful_time = start_time;
        fmi2Status::OK
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> fmi2Status {
        self.state = State::INITIALIZATION_MODE;
        self.time = self.start_time;
        self.dirty = true;
        let t = self.time;
        match self.hook(t, |m, v, c| m.enter_initialization(v, c)) {
            Ok(()) => fmi2Status::OK,
            Err(e) => self.model_failed(Function::EnterInitializationMode, e),
        }
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> fmi2Status {
        let t = self.time;
        if let Err(e) = self.hook(t, |m, v, c| m.exit_initialization(v, c)) {
            return self.model_failed(Function::ExitInitializationMode, e);
        }
        self.state = State::STEP_COMPLETE;
        self.dirty = true;
        self.last_successful_time = self.time;
        self.event("fmi2ExitInitializationMode: step mode");
        fmi2Status::OK
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> fmi2Status {
        self.state = State::TERMINATED;
        fmi2Status::OK
    }

    /// fmi2Reset: variables back to their start values, a new model state, state
    /// instantiated. Saved FMU states are kept (they still belong to the instance).
    pub fn reset(&mut self) -> fmi2Status {
        self.vars = M::Variables::default();
        self.model = M::new(&self.vars);
        self.state = State::INSTANTIATED;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.tolerance = None;
        self.last_successful_time = 0.0;
        self.dirty = true;
        self.strings.clear();
        self.event("fmi2Reset: back to instantiated");
        fmi2Status::OK
    }

    /// Checks that every value reference in `vrs` is known to `table` (the instance's,
    /// cloned by the caller so that errors can be logged while it is borrowed) and has
    /// type `ty`; the error names the first bad one. Nothing is collected: get and set
    /// run at every communication step, and this keeps them free of allocation.
    #[inline]
    fn check_refs(
        &mut self,
        table: &Table<M::Variables>,
        f: Function,
        vrs: &[u32],
        ty: VarType,
    ) -> Result<(), fmi2Status> {
        for &vr in vrs {
            match table.by_vr(vr) {
                Some(v) if v.var_type == ty => {}
                found => return Err(self.bad_reference(f, vr, found, ty)),
            }
        }
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn bad_reference(
        &mut self,
        f: Function,
        vr: u32,
        found: Option<&Variable<M::Variables>>,
        ty: VarType,
    ) -> fmi2Status {
        let msg = match found {
            None => format!("unknown value reference {vr}"),
            Some(v) => format!(
                "{} is a {}, not a {}",
                v.label(),
                v.var_type.name(),
                ty.name()
            ),
        };
        self.fail(f, &msg)
    }

    /// The C API passes one count for both arrays; the safe API checks they agree.
    #[inline]
    fn same_length(&mut self, f: Function, nvr: usize, nvalues: usize) -> Result<(), fmi2Status> {
        if nvr == nvalues {
            Ok(())
        } else {
            Err(self.lengths_differ(f, nvr, nvalues))
        }
    }

    #[cold]
    #[inline(never)]
    fn lengths_differ(&mut self, f: Function, nvr: usize, nvalues: usize) -> fmi2Status {
        self.fail(f, &format!("{nvr} value references but {nvalues} values"))
    }

    /// Recomputes outputs if anything changed since the last computation.
    fn refresh(&mut self, f: Function) -> Result<(), fmi2Status> {
        if !self.dirty || self.state == State::ERROR {
            return Ok(());
        }
        let t = self.time;
        match self.hook(t, |m, v, c| m.calculate_values(v, c)) {
            Ok(()) => {
                self.dirty = false;
                Ok(())
            }
            Err(e) => Err(self.model_failed(f, e)),
        }
    }

    /// Writes the values of `vrs` (all of type `ty`) into `out`, outputs computed first
    /// if needed; `from` unwraps a [`Value`] of that type.
    fn get_into<T>(
        &mut self,
        f: Function,
        vrs: &[u32],
        ty: VarType,
        out: &mut [T],
        from: impl Fn(Value) -> Option<T>,
    ) -> fmi2Status {
        if let Err(s) = self.same_length(f, vrs.len(), out.len()) {
            return s;
        }
        let table = Arc::clone(&self.table);
        if let Err(s) = self.check_refs(&table, f, vrs, ty) {
            return s;
        }
        if let Err(s) = self.refresh(f) {
            return s;
        }
        for (o, &vr) in out.iter_mut().zip(vrs) {
            // check_refs proved that every reference is known and of type `ty`.
            if let Some(x) = table.by_vr(vr).and_then(|v| from(v.get(&self.vars))) {
                *o = x;
            }
        }
        fmi2Status::OK
    }

    /// fmi2GetReal. No NaN or infinity leaves the FMU: a model that diverged (from a
    /// corrupt but in-range state, say) answers fmi2Error naming the variable. Only the
    /// values asked for are checked (one compare each), so the step path stays as it was.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        let f = Function::GetReal;
        let s = self.get_into(f, vrs, VarType::Real, out, |v| match v {
            Value::Real(x) => Some(x),
            _ => None,
        });
        if s != fmi2Status::OK {
            return s;
        }
        if let Some(k) = out.iter().position(|x| !x.is_finite()) {
            let table = Arc::clone(&self.table);
            let label = table.by_vr(vrs[k]).map(|v| v.label()).unwrap_or_default();
            let msg = format!(
                "{label} = {:?} at t = {} is not finite (the model diverged)",
                out[k], self.time
            );
            return self.fail(f, &msg);
        }
        fmi2Status::OK
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> fmi2Status {
        self.get_into(
            Function::GetInteger,
            vrs,
            VarType::Integer,
            out,
            |v| match v {
                Value::Integer(x) => Some(x),
                _ => None,
            },
        )
    }

    /// fmi2GetBoolean (fmi2True/fmi2False).
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> fmi2Status {
        self.get_into(
            Function::GetBoolean,
            vrs,
            VarType::Boolean,
            out,
            |v| match v {
                Value::Boolean(x) => Some(i32::from(x)),
                _ => None,
            },
        )
    }

    /// fmi2GetString: the strings stay valid until the next fmi2GetString, fmi2Reset or
    /// fmi2FreeInstance on this instance.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&[CString], fmi2Status> {
        let f = Function::GetString;
        let table = Arc::clone(&self.table);
        self.check_refs(&table, f, vrs, VarType::String)?;
        self.refresh(f)?;
        self.strings = vrs
            .iter()
            .map(|&vr| match table.by_vr(vr).map(|v| v.get(&self.vars)) {
                Some(Value::String(s)) => to_cstring(&s),
                _ => CString::default(),
            })
            .collect();
        Ok(&self.strings)
    }

    /// Whether `v` can be set now: an input, a tunable parameter, or a fixed one before
    /// initialization ends.
    #[inline]
    fn may_set(&self, v: &Variable<M::Variables>) -> bool {
        let before_exit = matches!(self.state, State::INSTANTIATED | State::INITIALIZATION_MODE);
        match (v.causality, v.variability) {
            (Causality::Input, _) => true,
            (Causality::Parameter, Variability::Tunable) => true,
            (Causality::Parameter, Variability::Fixed) => before_exit,
            _ => false,
        }
    }

    /// Why `v` cannot be set now (when [`Instance::may_set`] says so).
    #[cold]
    #[inline(never)]
    fn refusal(&self, v: &Variable<M::Variables>) -> String {
        match (v.causality, v.variability) {
            (Causality::Parameter, Variability::Fixed) => format!(
                "{} is a fixed parameter: it can only be set before \
                 fmi2ExitInitializationMode (state is {})",
                v.label(),
                self.state.name()
            ),
            (Causality::Parameter, other) => format!(
                "{} is a {} parameter and cannot be set",
                v.label(),
                other.name()
            ),
            (c, _) => format!("{} has causality {} and cannot be set", v.label(), c.name()),
        }
    }

    /// Checks then writes `values` to `vrs` (all of type `ty`): unknown references,
    /// type mismatches, variables that cannot be set now and non-finite Reals are
    /// refused before anything is written. `values` is walked twice (check, then write),
    /// hence `Clone`; for numbers it is a mapped slice iterator, so nothing is allocated.
    fn set_values(
        &mut self,
        f: Function,
        vrs: &[u32],
        ty: VarType,
        values: impl Iterator<Item = Value> + Clone,
    ) -> fmi2Status {
        let table = Arc::clone(&self.table);
        if let Err(s) = self.check_refs(&table, f, vrs, ty) {
            return s;
        }
        for (&vr, x) in vrs.iter().zip(values.clone()) {
            // check_refs proved that every reference is known.
            let Some(v) = table.by_vr(vr) else { continue };
            if !self.may_set(v) {
                let why = self.refusal(v);
                return self.fail(f, &why);
            }
            if let Value::Real(r) = x {
                if !r.is_finite() {
                    return self.fail(
                        f,
                        &format!("{} refused: value {r} is not finite", v.label()),
                    );
                }
            }
        }
        for (&vr, x) in vrs.iter().zip(values) {
            if let Some(v) = table.by_vr(vr) {
                v.set(&mut self.vars, x);
            }
        }
        if !vrs.is_empty() {
            self.dirty = true;
        }
        fmi2Status::OK
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        if let Err(s) = self.same_length(Function::SetReal, vrs.len(), values.len()) {
            return s;
        }
        let vals = values.iter().map(|&x| Value::Real(x));
        self.set_values(Function::SetReal, vrs, VarType::Real, vals)
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        if let Err(s) = self.same_length(Function::SetInteger, vrs.len(), values.len()) {
            return s;
        }
        let vals = values.iter().map(|&x| Value::Integer(x));
        self.set_values(Function::SetInteger, vrs, VarType::Integer, vals)
    }

    /// fmi2SetBoolean (any non-zero value is true).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        if let Err(s) = self.same_length(Function::SetBoolean, vrs.len(), values.len()) {
            return s;
        }
        let vals = values.iter().map(|&x| Value::Boolean(x != 0));
        self.set_values(Function::SetBoolean, vrs, VarType::Boolean, vals)
    }

    /// fmi2SetString; `None` stands for a null `fmi2String` (refused).
    pub fn set_string(&mut self, vrs: &[u32], values: &[Option<String>]) -> fmi2Status {
        if let Err(s) = self.same_length(Function::SetString, vrs.len(), values.len()) {
            return s;
        }
        let f = Function::SetString;
        let mut vals = Vec::with_capacity(values.len());
        for (k, v) in values.iter().enumerate() {
            match v {
                Some(s) => vals.push(Value::String(s.clone())),
                None => {
                    return self.fail(
                        f,
                        &format!("value[{k}] (value reference {}) is a null pointer", vrs[k]),
                    )
                }
            }
        }
        self.set_values(f, vrs, VarType::String, vals.into_iter())
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> fmi2Status {
        let f = Function::DoStep;
        if !(h.is_finite() && h > 0.0) {
            return self.fail(
                f,
                &format!("communicationStepSize must be positive and finite, got {h}"),
            );
        }
        if h > M::MAX_STEP {
            return self.fail(
                f,
                &format!(
                    "communicationStepSize {h} s exceeds this FMU's maximum step of {} s \
                     (take several smaller steps)",
                    M::MAX_STEP
                ),
            );
        }
        let tol = TIME_TOLERANCE * self.time.abs().max(h).max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return self.fail(
                f,
                &format!(
                    "currentCommunicationPoint {t} does not match the instance's time {} \
                     (restore an FMU state to go back in time)",
                    self.time
                ),
            );
        }
        match self.hook(t, |m, v, c| m.do_step(v, c, h)) {
            Ok(()) => {
                self.time = t + h;
                self.last_successful_time = self.time;
                self.dirty = true;
                fmi2Status::OK
            }
            Err(e) => {
                let discard = e.severity == Severity::Discard;
                let s = self.model_failed(f, e);
                if discard {
                    self.state = State::STEP_FAILED;
                }
                s
            }
        }
    }

    /// An optional capability this FMU does not have (capability flag false).
    pub fn unsupported(&mut self, f: Function, why: &str) -> fmi2Status {
        self.fail(f, &format!("not supported: {why}"))
    }

    /// fmi2GetStatus: no asynchronous step ever runs, so nothing to report.
    pub fn get_status(&mut self, kind: fmi2StatusKind) -> Result<fmi2Status, fmi2Status> {
        Err(self.discard(
            Function::GetStatus,
            &format!(
                "status kind {} not available: steps are synchronous",
                kind_name(kind)
            ),
        ))
    }

    /// fmi2GetRealStatus: `fmi2LastSuccessfulTime`.
    pub fn get_real_status(&mut self, kind: fmi2StatusKind) -> Result<f64, fmi2Status> {
        if kind == fmi2StatusKind::LastSuccessfulTime {
            Ok(self.last_successful_time)
        } else {
            Err(self.discard(
                Function::GetRealStatus,
                &format!("status kind {} has no Real value", kind_name(kind)),
            ))
        }
    }

    /// fmi2GetIntegerStatus: no status kind has an Integer value.
    pub fn get_integer_status(&mut self, kind: fmi2StatusKind) -> Result<i32, fmi2Status> {
        Err(self.discard(
            Function::GetIntegerStatus,
            &format!("status kind {} has no Integer value", kind_name(kind)),
        ))
    }

    /// fmi2GetBooleanStatus: `fmi2Terminated` (the FMU never asks to stop early).
    pub fn get_boolean_status(&mut self, kind: fmi2StatusKind) -> Result<bool, fmi2Status> {
        if kind == fmi2StatusKind::Terminated {
            Ok(false)
        } else {
            Err(self.discard(
                Function::GetBooleanStatus,
                &format!("status kind {} has no Boolean value", kind_name(kind)),
            ))
        }
    }

    /// fmi2GetStringStatus: no pending step, so nothing to describe.
    pub fn get_string_status(&mut self, kind: fmi2StatusKind) -> Result<(), fmi2Status> {
        Err(self.discard(
            Function::GetStringStatus,
            &format!(
                "status kind {} not available: steps are synchronous",
                kind_name(kind)
            ),
        ))
    }

    fn snapshot(&self) -> Saved<M> {
        Saved {
            vars: self.vars.clone(),
            model: self.model.clone(),
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            tolerance: self.tolerance,
            last_successful_time: self.last_successful_time,
            state: self.state,
            dirty: self.dirty,
        }
    }

    fn unknown_state(&mut self, f: Function, h: Handle) -> fmi2Status {
        let why = self.saved.why_not_live(h);
        self.fail(
            f,
            &format!("FMU state {h:#x} is not a live state of this instance: {why}"),
        )
    }

    /// Stores a new saved state, refused when no unique handle is left.
    fn insert_state(&mut self, f: Function, s: Saved<M>) -> Result<Handle, fmi2Status> {
        match self.saved.insert(s) {
            Some(h) => Ok(h),
            None => Err(self.fail(
                f,
                "no FMU state handle left (2^32 states made by this instance, or 2^31 \
                 instances in this process)",
            )),
        }
    }

    /// fmi2GetFMUstate: a new state (`existing == None`) or one overwritten.
    pub fn get_fmu_state(&mut self, existing: Option<Handle>) -> Result<Handle, fmi2Status> {
        let snap = self.snapshot();
        match existing {
            None => self.insert_state(Function::GetFMUstate, snap),
            Some(h) => match self.saved.get_mut(h) {
                Some(s) => {
                    *s = snap;
                    Ok(h)
                }
                None => Err(self.unknown_state(Function::GetFMUstate, h)),
            },
        }
    }

    /// fmi2SetFMUstate.
    pub fn set_fmu_state(&mut self, h: Handle) -> fmi2Status {
        let Some(s) = self.saved.get(h).cloned() else {
            return self.unknown_state(Function::SetFMUstate, h);
        };
        self.vars = s.vars;
        self.model = s.model;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.tolerance = s.tolerance;
        self.last_successful_time = s.last_successful_time;
        self.state = s.state;
        self.dirty = s.dirty;
        fmi2Status::OK
    }

    /// fmi2FreeFMUstate.
    pub fn free_fmu_state(&mut self, h: Handle) -> fmi2Status {
        if self.saved.remove(h) {
            fmi2Status::OK
        } else {
            self.unknown_state(Function::FreeFMUstate, h)
        }
    }

    /// The serialized bytes of a state.
    pub fn serialize_fmu_state(&mut self, f: Function, h: Handle) -> Result<Vec<u8>, fmi2Status> {
        match self.saved.get(h) {
            Some(s) => Ok(fmu_state::serialize(s, &self.guid, &self.table)),
            None => Err(self.unknown_state(f, h)),
        }
    }

    /// fmi2DeSerializeFMUstate: a new state (`existing == None`) or one overwritten.
    pub fn deserialize_fmu_state(
        &mut self,
        bytes: &[u8],
        existing: Option<Handle>,
    ) -> Result<Handle, fmi2Status> {
        let f = Function::DeSerializeFMUstate;
        let saved = match fmu_state::deserialize::<M>(bytes, &self.guid, &self.table) {
            Ok(s) => s,
            Err(e) => return Err(self.fail(f, &format!("invalid serialized state: {e}"))),
        };
        if let Err(e) = self.outputs_of(&saved) {
            return Err(self.fail(f, &format!("invalid serialized state: {e}")));
        }
        match existing {
            None => self.insert_state(f, saved),
            Some(h) => match self.saved.get_mut(h) {
                Some(s) => {
                    *s = saved;
                    Ok(h)
                }
                None => Err(self.unknown_state(f, h)),
            },
        }
    }

    /// Computes the outputs of a restored state on a copy and checks them: every value
    /// of the state may lie in its range and their combination still overflow (huge
    /// gains times a huge reference), so a state whose outputs are not finite is refused
    /// here, off the step path, naming the first such output.
    fn outputs_of(&self, saved: &Saved<M>) -> Result<(), String> {
        if matches!(
            saved.state,
            State::INSTANTIATED | State::INITIALIZATION_MODE
        ) {
            return Ok(());
        }
        let (mut model, mut vars) = (saved.model.clone(), saved.vars.clone());
        let ctx = Context {
            time: saved.time,
            mode: Mode::Step,
            start_time: saved.start_time,
            stop_time: saved.stop_time,
            tolerance: saved.tolerance,
            logger: &self.logger,
        };
        model
            .calculate_values(&mut vars, &ctx)
            .map_err(|e| format!("its outputs cannot be computed: {}", e.message))?;
        for v in self.table.variables() {
            if v.causality == Causality::Output {
                if let Value::Real(x) = v.get(&vars) {
                    if !x.is_finite() {
                        return Err(format!("output {} = {x:?} is not finite", v.label()));
                    }
                }
            }
        }
        Ok(())
    }

    /// The context hooks would get now (for tests of models through the framework).
    pub fn context(&self) -> Context<'_> {
        self.ctx(self.time)
    }
}

fn kind_name(k: fmi2StatusKind) -> String {
    match k {
        fmi2StatusKind::DoStepStatus => "fmi2DoStepStatus".into(),
        fmi2StatusKind::PendingStatus => "fmi2PendingStatus".into(),
        fmi2StatusKind::LastSuccessfulTime => "fmi2LastSuccessfulTime".into(),
        fmi2StatusKind::Terminated => "fmi2Terminated".into(),
        other => format!("fmi2StatusKind({})", other.0),
    }
}
