//! One instance of a loaded FMU, with typed helpers returning the raw statuses.

use std::ffi::{c_char, CStr, CString};

use fmi2_sys::*;

use fmi2_host::{Api, Callbacks};

use testkit::Log;

/// A live instance, freed on drop.
pub struct Slave<'a> {
    /// The library it came from.
    pub lib: &'a Api,
    /// The component pointer.
    pub c: fmi2Component,
    /// Where its messages go.
    pub log: Log,
    _callbacks: Callbacks,
}

impl<'a> Slave<'a> {
    /// fmi2Instantiate as co-simulation with logging on; `None` if refused.
    pub fn new(lib: &'a Api, name: &str, guid: &str) -> Option<Slave<'a>> {
        let log = Log::new();
        let cb = log.callbacks(name);
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        // SAFETY: valid NUL-terminated strings and callbacks that outlive the instance
        // (owned by the Slave, dropped after fmi2FreeInstance).
        let c = unsafe {
            (lib.instantiate)(
                name.as_ptr(),
                fmi2Type::CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                cb.functions(),
                fmi2False,
                fmi2True,
            )
        };
        (!c.is_null()).then(|| Slave {
            lib,
            c,
            log,
            _callbacks: cb,
        })
    }

    /// fmi2SetupExperiment with a start time and no stop time or tolerance.
    pub fn setup(&self, start: f64) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { (self.lib.setup_experiment)(self.c, fmi2False, 0.0, start, fmi2False, 0.0) }
    }
    /// fmi2EnterInitializationMode.
    pub fn enter_init(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { (self.lib.enter_initialization_mode)(self.c) }
    }
    /// fmi2ExitInitializationMode.
    pub fn exit_init(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { (self.lib.exit_initialization_mode)(self.c) }
    }
    /// fmi2Terminate.
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { (self.lib.terminate)(self.c) }
    }
    /// fmi2Reset.
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { (self.lib.reset)(self.c) }
    }
    /// setup(0) + enter + exit: step mode at t = 0.
    pub fn initialize(&self) {
        assert_eq!(self.setup(0.0), fmi2Status::OK, "{}", self.log.dump());
        assert_eq!(self.enter_init(), fmi2Status::OK, "{}", self.log.dump());
        assert_eq!(self.exit_init(), fmi2Status::OK, "{}", self.log.dump());
    }
    /// fmi2SetReal.
    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: live instance, arrays of nvr elements.
        unsafe { (self.lib.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    /// fmi2GetReal.
    pub fn get_real(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: live instance, arrays of nvr elements.
        let s = unsafe { (self.lib.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    /// fmi2SetInteger.
    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        // SAFETY: live instance, arrays of nvr elements.
        unsafe { (self.lib.set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    /// fmi2SetBoolean.
    pub fn set_boolean(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        // SAFETY: live instance, arrays of nvr elements.
        unsafe { (self.lib.set_boolean)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    /// fmi2GetBoolean.
    pub fn get_boolean(&self, vrs: &[u32]) -> (fmi2Status, Vec<i32>) {
        let mut out = vec![-1; vrs.len()];
        // SAFETY: live instance, arrays of nvr elements.
        let s =
            unsafe { (self.lib.get_boolean)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    /// fmi2DoStep.
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { (self.lib.do_step)(self.c, t, h, fmi2False) }
    }
    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&self) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: live instance, pointer to a local.
        let st = unsafe { (self.lib.get_fmu_state)(self.c, &mut s) };
        (st, s)
    }
    /// fmi2SetFMUstate.
    // FMU states are opaque handles that our FMUs check and never dereference; passing
    // any value (also a wrong one, which the misuse tests do) is safe.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        // SAFETY: live instance.
        unsafe { (self.lib.set_fmu_state)(self.c, s) }
    }
    /// fmi2FreeFMUstate (the handle is nulled on success).
    pub fn free_state(&self, s: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: live instance, pointer to the caller's handle.
        unsafe { (self.lib.free_fmu_state)(self.c, s) }
    }
    /// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate.
    // FMU states are opaque handles that our FMUs check and never dereference; passing
    // any value (also a wrong one, which the misuse tests do) is safe.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize(&self, s: fmi2FMUstate) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: live instance, pointer to a local.
        let st = unsafe { (self.lib.serialized_fmu_state_size)(self.c, s, &mut size) };
        if st != fmi2Status::OK {
            return (st, Vec::new());
        }
        let mut buf = vec![0u8; size];
        // SAFETY: live instance, buffer of `size` bytes.
        let st = unsafe {
            (self.lib.serialize_fmu_state)(self.c, s, buf.as_mut_ptr() as *mut fmi2Byte, size)
        };
        (st, buf)
    }
    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: live instance, buffer of len bytes, pointer to a local.
        let st = unsafe {
            (self.lib.deserialize_fmu_state)(
                self.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut s,
            )
        };
        (st, s)
    }
    /// fmi2SetDebugLogging with these category names.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> fmi2Status {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap())
            .collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: live instance, array of valid strings.
        unsafe {
            (self.lib.set_debug_logging)(
                self.c,
                if on { fmi2True } else { fmi2False },
                ptrs.len(),
                ptrs.as_ptr(),
            )
        }
    }
    /// fmi2GetRealStatus.
    pub fn real_status(&self, kind: fmi2StatusKind) -> (fmi2Status, f64) {
        let mut x = f64::NAN;
        // SAFETY: live instance, pointer to a local.
        let s = unsafe { (self.lib.get_real_status)(self.c, kind, &mut x) };
        (s, x)
    }
    /// fmi2GetBooleanStatus.
    pub fn boolean_status(&self, kind: fmi2StatusKind) -> (fmi2Status, i32) {
        let mut x = -1;
        // SAFETY: live instance, pointer to a local.
        let s = unsafe { (self.lib.get_boolean_status)(self.c, kind, &mut x) };
        (s, x)
    }
}

impl Drop for Slave<'_> {
    fn drop(&mut self) {
        // SAFETY: live instance, freed once here.
        unsafe { (self.lib.free_instance)(self.c) }
    }
}

/// A C string returned by an FMU, as Rust text.
///
/// # Safety
/// `p` is null or a NUL-terminated string valid now.
pub unsafe fn c_text(p: *const c_char) -> Option<String> {
    // SAFETY: as the caller guarantees.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
}
