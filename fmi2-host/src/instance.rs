//! A safe wrapper around one FMU instance, with one thin, typed method per C function
//! (as `fmpy.fmi2.FMU2Slave` does in Python). Each call is recorded in
//! [`current_call`] while it runs.
//!
//! The methods return the raw [`fmi2Status`]; deciding what a status means for the
//! simulation is the master's business. Slices replace pointer/length pairs, so a call
//! can never read or write out of bounds: each method checks that the value-reference
//! slice and the value slice have the same length before it calls into the FMU.

use std::ffi::{c_char, CStr, CString};
use std::sync::Arc;

use fmi2_sys::*;

use crate::current_call;
use crate::error::{Error, Result};
use crate::library::{owned, Library};
use crate::logger::{Callbacks, Logger};

fn boolean(b: bool) -> fmi2Boolean {
    if b {
        fmi2True
    } else {
        fmi2False
    }
}

fn check_len(vr: usize, values: usize) {
    assert_eq!(
        vr, values,
        "value-reference and value slices must have the same length"
    );
}

/// Reusable storage for string exchange (pointer slots and NUL-terminated copies).
#[derive(Debug, Default)]
pub struct StringScratch {
    ptrs: Vec<fmi2String>,
    bytes: Vec<Vec<u8>>,
}

/// A saved FMU state (`fmi2FMUstate`), valid for the instance that produced it.
#[derive(Debug)]
pub struct FmuState(fmi2FMUstate);

/// One FMU instance: the component pointer and what must outlive it.
///
/// Dropping it calls `fmi2FreeInstance`, except after `fmi2Fatal`, when the standard
/// forbids any further call ([`Instance::mark_fatal`]).
///
/// It stays on the thread that created it, whose call record it holds
/// ([`current_call::hold`]): it is neither `Send` nor `Sync`.
///
/// ```compile_fail
/// fn send<T: Send>() {}
/// send::<fmi2_host::Instance>();
/// ```
///
/// ```compile_fail
/// fn sync<T: Sync>() {}
/// sync::<fmi2_host::Instance>();
/// ```
pub struct Instance {
    lib: Arc<Library>,
    c: fmi2Component,
    name: String,
    /// The name's slot in the current-call record ([`current_call::register`]).
    slot: u32,
    /// The current-call record of the thread that created it, which makes every call
    /// (an instance is neither `Send` nor `Sync`).
    record: current_call::Holder,
    fatal: bool,
    // The FMU may keep pointers into it until fmi2FreeInstance (see Drop).
    _callbacks: Callbacks,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .finish()
    }
}

/// Converts to a C string, refusing interior NULs with an error naming `what`.
fn c_string(s: &str, what: &str) -> Result<CString> {
    CString::new(s).map_err(|_| Error::Nul {
        what: what.to_owned(),
        value: s.to_owned(),
    })
}

impl Instance {
    /// `fmi2Instantiate` as co-simulation. Messages go to `log` under `name`; a NULL
    /// component is an error with what `log` recalls of that instance.
    pub fn instantiate(
        lib: Arc<Library>,
        name: &str,
        guid: &str,
        resource_uri: &str,
        visible: bool,
        logging_on: bool,
        log: Arc<dyn Logger>,
    ) -> Result<Self> {
        let c_name = c_string(name, "instance name")?;
        let c_guid = c_string(guid, "GUID")?;
        let c_uri = c_string(resource_uri, "resource location")?;
        let callbacks = Callbacks::new(log.clone(), name);
        let slot = current_call::register(name);
        let record = current_call::hold();
        let call = record.enter(slot, const { current_call::code("fmi2Instantiate") });
        // SAFETY: all strings are NUL-terminated and live across the call; the callbacks
        // are boxed in a `Callbacks` owned by the returned Instance, so they stay valid
        // for as long as the FMU may use them.
        let c = unsafe {
            (lib.api.instantiate)(
                c_name.as_ptr(),
                fmi2Type::CoSimulation,
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                callbacks.functions(),
                boolean(visible),
                boolean(logging_on),
            )
        };
        call.leave();
        if c.is_null() {
            current_call::unregister(slot);
            return Err(Error::Instantiate {
                instance: name.to_owned(),
                log: log.recent(name),
            });
        }
        Ok(Self {
            lib,
            c,
            name: name.to_owned(),
            slot,
            record,
            fatal: false,
            _callbacks: callbacks,
        })
    }

    /// Runs one FMI call, recorded as the current call for crash reports and the
    /// watchdog (a few plain stores).
    #[inline(always)]
    fn call<R>(&self, function: u8, f: impl FnOnce() -> R) -> R {
        let call = self.record.enter(self.slot, function);
        let r = f();
        call.leave();
        r
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Records that a call answered `fmi2Fatal`: no function may be called afterwards,
    /// not even `fmi2FreeInstance`.
    pub fn mark_fatal(&mut self) {
        self.fatal = true;
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Result<fmi2Status> {
        let owned = categories
            .iter()
            .map(|c| c_string(c, "log category"))
            .collect::<Result<Vec<_>>>()?;
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `ptrs` holds `ptrs.len()` valid NUL-terminated strings for the call.
        Ok(unsafe {
            (self.lib.api.set_debug_logging)(self.c, boolean(on), ptrs.len(), ptrs.as_ptr())
        })
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> fmi2Status {
        // SAFETY: scalar arguments only; `self.c` is a live component.
        self.call(
            const { current_call::code("fmi2SetupExperiment") },
            || unsafe {
                (self.lib.api.setup_experiment)(
                    self.c,
                    boolean(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    start,
                    boolean(stop.is_some()),
                    stop.unwrap_or(0.0),
                )
            },
        )
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&self) -> fmi2Status {
        // SAFETY: `self.c` is a live component.
        self.call(
            const { current_call::code("fmi2EnterInitializationMode") },
            || unsafe { (self.lib.api.enter_initialization_mode)(self.c) },
        )
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&self) -> fmi2Status {
        // SAFETY: `self.c` is a live component.
        self.call(
            const { current_call::code("fmi2ExitInitializationMode") },
            || unsafe { (self.lib.api.exit_initialization_mode)(self.c) },
        )
    }

    /// `fmi2Terminate`.
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: `self.c` is a live component.
        self.call(const { current_call::code("fmi2Terminate") }, || unsafe {
            (self.lib.api.terminate)(self.c)
        })
    }

    /// `fmi2Reset`.
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: `self.c` is a live component.
        unsafe { (self.lib.api.reset)(self.c) }
    }

    /// `fmi2GetReal`.
    pub fn get_real(&self, vr: &[u32], values: &mut [f64]) -> fmi2Status {
        check_len(vr.len(), values.len());
        // SAFETY: both buffers hold `vr.len()` elements.
        self.call(const { current_call::code("fmi2GetReal") }, || unsafe {
            (self.lib.api.get_real)(self.c, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        })
    }

    /// `fmi2SetReal`.
    pub fn set_real(&self, vr: &[u32], values: &[f64]) -> fmi2Status {
        check_len(vr.len(), values.len());
        // SAFETY: both buffers hold `vr.len()` elements.
        self.call(const { current_call::code("fmi2SetReal") }, || unsafe {
            (self.lib.api.set_real)(self.c, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&self, vr: &[u32], values: &mut [i32]) -> fmi2Status {
        check_len(vr.len(), values.len());
        // SAFETY: both buffers hold `vr.len()` elements.
        self.call(const { current_call::code("fmi2GetInteger") }, || unsafe {
            (self.lib.api.get_integer)(self.c, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        })
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(&self, vr: &[u32], values: &[i32]) -> fmi2Status {
        check_len(vr.len(), values.len());
        // SAFETY: both buffers hold `vr.len()` elements.
        self.call(const { current_call::code("fmi2SetInteger") }, || unsafe {
            (self.lib.api.set_integer)(self.c, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// `fmi2GetBoolean` (values are `fmi2True`/`fmi2False` as C ints).
    pub fn get_boolean(&self, vr: &[u32], values: &mut [fmi2Boolean]) -> fmi2Status {
        check_len(vr.len(), values.len());
        // SAFETY: both buffers hold `vr.len()` elements.
        self.call(const { current_call::code("fmi2GetBoolean") }, || unsafe {
            (self.lib.api.get_boolean)(self.c, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        })
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&self, vr: &[u32], values: &[fmi2Boolean]) -> fmi2Status {
        check_len(vr.len(), values.len());
        // SAFETY: both buffers hold `vr.len()` elements.
        self.call(const { current_call::code("fmi2SetBoolean") }, || unsafe {
            (self.lib.api.set_boolean)(self.c, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// `fmi2GetString`: copies each string (without its NUL) into the matching buffer,
    /// reusing the buffers' capacity, so a steady exchange does not allocate.
    pub fn get_string(
        &self,
        vr: &[u32],
        values: &mut [Vec<u8>],
        scratch: &mut StringScratch,
    ) -> fmi2Status {
        check_len(vr.len(), values.len());
        scratch.ptrs.clear();
        scratch.ptrs.resize(vr.len(), std::ptr::null());
        // SAFETY: `scratch.ptrs` holds `vr.len()` pointer slots for the FMU to fill.
        let status = self.call(const { current_call::code("fmi2GetString") }, || unsafe {
            (self.lib.api.get_string)(self.c, vr.as_ptr(), vr.len(), scratch.ptrs.as_mut_ptr())
        });
        if status.0 <= fmi2Status::Warning.0 {
            for (buf, &p) in values.iter_mut().zip(scratch.ptrs.iter()) {
                buf.clear();
                if !p.is_null() {
                    // SAFETY: the FMU returned NUL-terminated strings valid until its next
                    // call; we copy them before calling it again.
                    buf.extend_from_slice(unsafe { CStr::from_ptr(p) }.to_bytes());
                }
            }
        }
        status
    }

    /// `fmi2SetString`: `values` are the strings' bytes without NUL (an interior NUL
    /// ends the text, as it would in C).
    pub fn set_string(
        &self,
        vr: &[u32],
        values: &[Vec<u8>],
        scratch: &mut StringScratch,
    ) -> fmi2Status {
        check_len(vr.len(), values.len());
        scratch.bytes.resize_with(values.len(), Vec::new);
        for (dst, src) in scratch.bytes.iter_mut().zip(values) {
            dst.clear();
            dst.extend(src.iter().copied().take_while(|&b| b != 0));
            dst.push(0);
        }
        scratch.ptrs.clear();
        scratch
            .ptrs
            .extend(scratch.bytes.iter().map(|s| s.as_ptr().cast::<c_char>()));
        // SAFETY: `scratch.ptrs` holds `vr.len()` NUL-terminated strings that live across
        // the call.
        self.call(const { current_call::code("fmi2SetString") }, || unsafe {
            (self.lib.api.set_string)(self.c, vr.as_ptr(), vr.len(), scratch.ptrs.as_ptr())
        })
    }

    /// `fmi2DoStep`.
    pub fn do_step(&self, t: f64, h: f64, no_set_fmu_state_prior: bool) -> fmi2Status {
        // SAFETY: scalar arguments only.
        self.call(const { current_call::code("fmi2DoStep") }, || unsafe {
            (self.lib.api.do_step)(self.c, t, h, boolean(no_set_fmu_state_prior))
        })
    }

    /// `fmi2CancelStep`.
    pub fn cancel_step(&self) -> fmi2Status {
        // SAFETY: `self.c` is a live component.
        unsafe { (self.lib.api.cancel_step)(self.c) }
    }

    /// `fmi2GetStatus`.
    pub fn get_status(&self, kind: fmi2StatusKind) -> (fmi2Status, fmi2Status) {
        let mut v = fmi2Status::OK;
        // SAFETY: `v` is a valid out pointer.
        (
            unsafe { (self.lib.api.get_status)(self.c, kind, &mut v) },
            v,
        )
    }

    /// `fmi2GetRealStatus`.
    pub fn get_real_status(&self, kind: fmi2StatusKind) -> (fmi2Status, f64) {
        let mut v = 0.0;
        // SAFETY: `v` is a valid out pointer.
        (
            self.call(
                const { current_call::code("fmi2GetRealStatus") },
                || unsafe { (self.lib.api.get_real_status)(self.c, kind, &mut v) },
            ),
            v,
        )
    }

    /// `fmi2GetIntegerStatus`.
    pub fn get_integer_status(&self, kind: fmi2StatusKind) -> (fmi2Status, i32) {
        let mut v = 0;
        // SAFETY: `v` is a valid out pointer.
        (
            unsafe { (self.lib.api.get_integer_status)(self.c, kind, &mut v) },
            v,
        )
    }

    /// `fmi2GetBooleanStatus`.
    pub fn get_boolean_status(&self, kind: fmi2StatusKind) -> (fmi2Status, bool) {
        let mut v = fmi2False;
        // SAFETY: `v` is a valid out pointer.
        (
            self.call(
                const { current_call::code("fmi2GetBooleanStatus") },
                || unsafe { (self.lib.api.get_boolean_status)(self.c, kind, &mut v) },
            ),
            v != fmi2False,
        )
    }

    /// `fmi2GetStringStatus`.
    pub fn get_string_status(&self, kind: fmi2StatusKind) -> (fmi2Status, String) {
        let mut v: fmi2String = std::ptr::null();
        // SAFETY: `v` is a valid out pointer; the string is copied right away.
        let s = unsafe { (self.lib.api.get_string_status)(self.c, kind, &mut v) };
        (s, owned(v))
    }

    /// `fmi2GetFMUstate` (a new state).
    pub fn get_fmu_state(&self) -> (fmi2Status, FmuState) {
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `st` is NULL, which asks the FMU to allocate a new state.
        (
            unsafe { (self.lib.api.get_fmu_state)(self.c, &mut st) },
            FmuState(st),
        )
    }

    /// `fmi2SetFMUstate`.
    pub fn set_fmu_state(&self, state: &FmuState) -> fmi2Status {
        // SAFETY: the state came from this instance's `get_fmu_state`/`deserialize`.
        unsafe { (self.lib.api.set_fmu_state)(self.c, state.0) }
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_fmu_state(&self, mut state: FmuState) -> fmi2Status {
        // SAFETY: the state came from this instance and is consumed here.
        unsafe { (self.lib.api.free_fmu_state)(self.c, &mut state.0) }
    }

    /// `fmi2SerializedFMUstateSize` then `fmi2SerializeFMUstate`.
    pub fn serialize_fmu_state(&self, state: &FmuState) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: `size` is a valid out pointer; the state came from this instance.
        let s = unsafe { (self.lib.api.serialized_fmu_state_size)(self.c, state.0, &mut size) };
        if s.0 > fmi2Status::Warning.0 {
            return (s, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: `bytes` holds `size` bytes.
        let s = unsafe {
            (self.lib.api.serialize_fmu_state)(self.c, state.0, bytes.as_mut_ptr().cast(), size)
        };
        (s, bytes)
    }

    /// `fmi2DeSerializeFMUstate`.
    pub fn deserialize_fmu_state(&self, bytes: &[u8]) -> (fmi2Status, FmuState) {
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `bytes` holds `bytes.len()` bytes; `st` is a valid out pointer.
        let s = unsafe {
            (self.lib.api.deserialize_fmu_state)(
                self.c,
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut st,
            )
        };
        (s, FmuState(st))
    }

    /// `fmi2GetDirectionalDerivative`.
    pub fn get_directional_derivative(
        &self,
        unknown: &[u32],
        known: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> fmi2Status {
        check_len(known.len(), dv_known.len());
        check_len(unknown.len(), dv_unknown.len());
        // SAFETY: each buffer has the length passed with it.
        unsafe {
            (self.lib.api.get_directional_derivative)(
                self.c,
                unknown.as_ptr(),
                unknown.len(),
                known.as_ptr(),
                known.len(),
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr(),
            )
        }
    }

    /// `fmi2SetRealInputDerivatives`.
    pub fn set_real_input_derivatives(
        &self,
        vr: &[u32],
        order: &[i32],
        values: &[f64],
    ) -> fmi2Status {
        check_len(vr.len(), order.len());
        check_len(vr.len(), values.len());
        // SAFETY: all three buffers hold `vr.len()` elements.
        unsafe {
            (self.lib.api.set_real_input_derivatives)(
                self.c,
                vr.as_ptr(),
                vr.len(),
                order.as_ptr(),
                values.as_ptr(),
            )
        }
    }

    /// `fmi2GetRealOutputDerivatives`.
    pub fn get_real_output_derivatives(
        &self,
        vr: &[u32],
        order: &[i32],
        values: &mut [f64],
    ) -> fmi2Status {
        check_len(vr.len(), order.len());
        check_len(vr.len(), values.len());
        // SAFETY: all three buffers hold `vr.len()` elements.
        unsafe {
            (self.lib.api.get_real_output_derivatives)(
                self.c,
                vr.as_ptr(),
                vr.len(),
                order.as_ptr(),
                values.as_mut_ptr(),
            )
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.fatal {
            // SAFETY: `self.c` is live and freed exactly once, here; the environment and
            // callbacks it may still use are dropped after this call.
            self.call(
                const { current_call::code("fmi2FreeInstance") },
                || unsafe { (self.lib.api.free_instance)(self.c) },
            )
        }
        current_call::unregister(self.slot);
    }
}
