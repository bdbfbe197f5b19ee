//! Saved FMU states (fmi2GetFMUstate / SetFMUstate / FreeFMUstate) and their serialized
//! form.
//!
//! An instance owns its saved states in a map keyed by a handle; the `fmi2FMUstate`
//! pointer the master holds is that handle, never an address. A handle is unique in the
//! process (per loaded copy of the FMU): it encodes the owning instance's id (a global
//! counter, never reused) and the state's number in that instance (a counter from 1,
//! never reused), mixed with a per-copy key so that small integers such as `(void*)1`
//! are not handles. So a state freed already, a state of another instance, or an
//! invented pointer is recognised, refused with fmi2Error and a message saying which of
//! the three it is, and never dereferenced; every state still held is dropped with the
//! instance. (Limits: 2^31 instances per process lifetime and 2^32 states per instance;
//! beyond, fmi2GetFMUstate is refused.)
//!
//! Byte format of a serialized state (all numbers little-endian, see [`crate::state_io`]):
//!
//! | field | type |
//! | --- | --- |
//! | magic `EXOFMU2S` | 8 bytes |
//! | format version ([`FORMAT_VERSION`]) | u32 |
//! | GUID of the model | string |
//! | time, start time | f64, f64 |
//! | stop time, tolerance | (bool defined, f64) each |
//! | last successful time | f64 |
//! | state-machine state | u32 (one [`State`] bit) |
//! | outputs stale | bool |
//! | number of variables, then per variable: vr u32, type u8, value | u64, ... |
//! | model's internal state ([`Model::save_state`]) | u64 length, bytes |
//! | FNV-1a checksum of everything before | u64 |

use std::collections::HashMap;
use std::sync::atomic::{AtomicU32, Ordering};

use crate::model::Model;
use crate::state::State;
use crate::state_io::{Field, StateError, StateReader, StateWriter};
use crate::variables::{Table, Value, VarType};

/// Magic bytes at the start of every serialized state.
pub const MAGIC: &[u8; 8] = b"EXOFMU2S";
/// Version of the byte format; bumped on any change, also of the models' records
/// (2: the project's models save their parameter records in the layout derived from
/// their types, [`crate::state_record`]).
pub const FORMAT_VERSION: u32 = 2;

/// Everything that makes up an instance's state, as saved by fmi2GetFMUstate.
#[derive(Clone)]
pub struct Saved<M: Model> {
    /// Variables.
    pub vars: M::Variables,
    /// Internal state.
    pub model: M,
    /// Instance time.
    pub time: f64,
    /// fmi2SetupExperiment start time.
    pub start_time: f64,
    /// fmi2SetupExperiment stop time.
    pub stop_time: Option<f64>,
    /// fmi2SetupExperiment tolerance.
    pub tolerance: Option<f64>,
    /// Time of the last successful step.
    pub last_successful_time: f64,
    /// State-machine state.
    pub state: State,
    /// Whether outputs must be recomputed before the next get.
    pub dirty: bool,
}

/// Handle of a saved state (never 0, never reused, unique across the instances of the
/// process; see the [module docs](self)).
pub type Handle = u64;

/// Ids of the instances' state stores: from 1, never reused.
static NEXT_OWNER: AtomicU32 = AtomicU32::new(1);

/// Mixed into every handle: from the address of this copy's counter (so another loaded
/// copy of the FMU disagrees), with the top bit set (so a handle is never null and no
/// small integer is one).
fn key() -> u64 {
    let a = &NEXT_OWNER as *const _ as u64;
    (a ^ (a >> 31)).wrapping_mul(0xbf58_476d_1ce4_e5b9) | 1 << 63
}

/// The saved states of one instance.
pub struct SavedStates<M: Model> {
    owner: u32,
    next: u32,
    saved: HashMap<Handle, Saved<M>>,
}

impl<M: Model> Default for SavedStates<M> {
    fn default() -> Self {
        SavedStates {
            owner: NEXT_OWNER.fetch_add(1, Ordering::Relaxed),
            next: 1,
            saved: HashMap::new(),
        }
    }
}

impl<M: Model> SavedStates<M> {
    /// Stores a new state and returns its handle (`None` once this instance has made
    /// 2^32 - 1 states, or the process 2^31 instances: no unique handle is left).
    pub fn insert(&mut self, s: Saved<M>) -> Option<Handle> {
        if self.next == u32::MAX || self.owner == 0 || self.owner >= 1 << 31 {
            return None;
        }
        let h = (u64::from(self.owner) << 32 | u64::from(self.next)) ^ key();
        self.next += 1;
        self.saved.insert(h, s);
        Some(h)
    }
    /// The state of a handle.
    pub fn get(&self, h: Handle) -> Option<&Saved<M>> {
        self.saved.get(&h)
    }
    /// The state of a handle, to overwrite it.
    pub fn get_mut(&mut self, h: Handle) -> Option<&mut Saved<M>> {
        self.saved.get_mut(&h)
    }
    /// Frees a state; `false` if the handle is not a live state of ours.
    pub fn remove(&mut self, h: Handle) -> bool {
        self.saved.remove(&h).is_some()
    }
    /// Why `h` is not a live state of this instance (for the error message).
    pub fn why_not_live(&self, h: Handle) -> &'static str {
        let raw = h ^ key();
        let (owner, number) = ((raw >> 32) as u32, raw as u32);
        if owner == self.owner && number != 0 && number < self.next {
            "it was freed already"
        } else if owner != self.owner && owner != 0 && owner < NEXT_OWNER.load(Ordering::Relaxed) {
            "it belongs to another instance of this FMU (a state is only valid for the \
             instance that made it)"
        } else {
            "this FMU never issued it (an invented or corrupted handle)"
        }
    }
    /// Number of states held.
    pub fn len(&self) -> usize {
        self.saved.len()
    }
    /// Whether no state is held.
    pub fn is_empty(&self) -> bool {
        self.saved.is_empty()
    }
}

fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn type_tag(t: VarType) -> u8 {
    match t {
        VarType::Real => 0,
        // An enumeration is held and exchanged as an Integer (FMI 2.0, 2.2.7).
        VarType::Integer | VarType::Enumeration => 1,
        VarType::Boolean => 2,
        VarType::String => 3,
    }
}

fn opt_f64(w: &mut StateWriter, x: Option<f64>) {
    w.bool(x.is_some());
    w.f64(x.unwrap_or(0.0));
}

fn read_opt_f64(r: &mut StateReader<'_>) -> Result<Option<f64>, StateError> {
    let defined = r.bool()?;
    let x = r.f64()?;
    Ok(defined.then_some(x))
}

/// Serializes a saved state of model `M`.
pub fn serialize<M: Model>(s: &Saved<M>, guid: &str, table: &Table<M::Variables>) -> Vec<u8> {
    let mut w = StateWriter::new();
    w.bytes(MAGIC);
    w.u32(FORMAT_VERSION);
    w.str(guid);
    w.f64(s.time);
    w.f64(s.start_time);
    opt_f64(&mut w, s.stop_time);
    opt_f64(&mut w, s.tolerance);
    w.f64(s.last_successful_time);
    w.u32(u32::from(s.state.bits()));
    w.bool(s.dirty);
    w.u64(table.variables().len() as u64);
    for v in table.variables() {
        w.u32(v.vr);
        w.u8(type_tag(v.var_type));
        match v.get(&s.vars) {
            Value::Real(x) => w.f64(x),
            Value::Integer(x) => w.i32(x),
            Value::Boolean(x) => w.bool(x),
            Value::String(x) => w.str(&x),
        }
    }
    let mut m = StateWriter::new();
    s.model.save_state(&mut m);
    let m = m.into_bytes();
    w.u64(m.len() as u64);
    w.bytes(&m);
    let mut bytes = w.into_bytes();
    let sum = checksum(&bytes);
    bytes.extend_from_slice(&sum.to_le_bytes());
    bytes
}

/// Reads a serialized state of model `M`, checking magic, version, checksum, GUID, the
/// variable table and every value; any mismatch is an error that says what is wrong.
pub fn deserialize<M: Model>(
    bytes: &[u8],
    guid: &str,
    table: &Table<M::Variables>,
) -> Result<Saved<M>, StateError> {
    if bytes.len() < MAGIC.len() + 4 + 8 {
        return Err(StateError(format!(
            "{} bytes are too few for a serialized FMU state",
            bytes.len()
        )));
    }
    if &bytes[..MAGIC.len()] != MAGIC {
        return Err(StateError(
            "not a serialized FMU state of this framework (bad magic bytes)".into(),
        ));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let mut r = StateReader::new(&body[MAGIC.len()..]);
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        return Err(StateError(format!(
            "serialized state format version {version}, this FMU reads version {FORMAT_VERSION}"
        )));
    }
    let mut sum8 = [0u8; 8];
    sum8.copy_from_slice(sum);
    if u64::from_le_bytes(sum8) != checksum(body) {
        return Err(StateError(
            "checksum mismatch: the state is corrupted".into(),
        ));
    }
    let their_guid = r.str()?;
    if their_guid != guid {
        return Err(StateError(format!(
            "state of another FMU (GUID {their_guid}, this FMU is {guid})"
        )));
    }
    // A right checksum proves no accident, not sense: every number is checked.
    let any_time = Field::new("time", f64::NEG_INFINITY, f64::INFINITY);
    let time = any_time.check(r.f64()?, None)?;
    let start_time = Field::new("start time", f64::NEG_INFINITY, time).check(r.f64()?, None)?;
    let stop_time = read_opt_f64(&mut r)?
        .map(|x| Field::new("stop time", start_time, f64::INFINITY).check(x, None))
        .transpose()?;
    let tolerance = read_opt_f64(&mut r)?
        .map(|x| Field::new("tolerance", f64::MIN_POSITIVE, f64::INFINITY).check(x, None))
        .transpose()?;
    let last_successful_time =
        Field::new("last successful time", start_time, time).check(r.f64()?, None)?;
    let bits = r.u32()?;
    let state = u16::try_from(bits)
        .ok()
        .and_then(State::from_bits)
        .filter(|s| *s != State::STEP_IN_PROGRESS && *s != State::FATAL)
        .ok_or_else(|| StateError(format!("invalid state-machine state {bits:#x}")))?;
    let dirty = r.bool()?;
    let n = r.u64()?;
    if n != table.variables().len() as u64 {
        return Err(StateError(format!(
            "{n} variables in the state, the model has {}",
            table.variables().len()
        )));
    }
    let mut vars = M::Variables::default();
    for v in table.variables() {
        let vr = r.u32()?;
        let tag = r.u8()?;
        if vr != v.vr || tag != type_tag(v.var_type) {
            return Err(StateError(format!(
                "variable table mismatch at value reference {vr} (expected {})",
                v.label()
            )));
        }
        let value = match v.var_type {
            VarType::Real => {
                // The same rule as fmi2SetReal: no variable holds a non-finite value.
                let x = r.f64()?;
                if !x.is_finite() {
                    return Err(StateError(format!(
                        "variable {} = {x:?} is not finite",
                        v.label()
                    )));
                }
                Value::Real(x)
            }
            VarType::Integer | VarType::Enumeration => Value::Integer(r.i32()?),
            VarType::Boolean => Value::Boolean(r.bool()?),
            VarType::String => Value::String(r.str()?),
        };
        v.set(&mut vars, value);
    }
    let len = r.u64()?;
    let len = usize::try_from(len)
        .ok()
        .filter(|&l| l <= r.remaining())
        .ok_or_else(|| StateError(format!("model state length {len} exceeds the data")))?;
    let model_bytes = r.bytes(len)?;
    let mut model = M::new(&vars);
    let mut mr = StateReader::new(model_bytes);
    model
        .restore_state(&mut mr)
        .map_err(|e| StateError(format!("model state: {e}")))?;
    mr.finish()
        .map_err(|e| StateError(format!("model state: {e}")))?;
    r.finish()?;
    Ok(Saved {
        vars,
        model,
        time,
        start_time,
        stop_time,
        tolerance,
        last_successful_time,
        state,
        dirty,
    })
}
