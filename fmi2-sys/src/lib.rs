//! The FMI 2.0 C types, declared once for the whole project.
//!
//! Transcribed from the standard's headers `fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`
//! and `fmi2Functions.h` (FMI 2.0.x, "default" types platform). The slave framework
//! (`fmi2-slave`) exports functions with exactly these signatures, and the master
//! (`orchestrator`) resolves them from loaded binaries through the `*Fn` pointer types.
//!
//! Only the co-simulation part of the API is declared: neither of our FMUs offers Model
//! Exchange, and the master only runs co-simulation FMUs.
//!
//! Enumerations that cross the boundary from foreign code (`fmi2Status`, `fmi2Type`,
//! `fmi2StatusKind`) are transparent integer newtypes rather than Rust `enum`s: a foreign
//! FMU or master may hand us any integer, and an out-of-range value in a Rust `enum` would
//! be undefined behaviour.
#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]
#![warn(missing_docs)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2TypesPlatform` of the default platform.
pub const TYPES_PLATFORM: &str = "default";
/// `fmi2Version`.
pub const VERSION: &str = "2.0";

/// Opaque pointer to one FMU instance.
pub type fmi2Component = *mut c_void;
/// Opaque pointer the master passes to `fmi2Instantiate` and gets back in callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// Opaque pointer to a saved FMU state.
pub type fmi2FMUstate = *mut c_void;
/// Handle of a variable, as in `modelDescription.xml`.
pub type fmi2ValueReference = c_uint;
/// Real value.
pub type fmi2Real = f64;
/// Integer value.
pub type fmi2Integer = c_int;
/// Boolean value: [`fmi2True`] or [`fmi2False`].
pub type fmi2Boolean = c_int;
/// Character of a string.
pub type fmi2Char = c_char;
/// Zero-terminated string.
pub type fmi2String = *const fmi2Char;
/// Byte of a serialized FMU state.
pub type fmi2Byte = c_char;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

/// Return status of every FMI function (`fmi2Status`).
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct fmi2Status(pub c_int);

impl fmi2Status {
    /// All well.
    pub const OK: Self = Self(0);
    /// Things are not quite right, but the computation can continue.
    pub const Warning: Self = Self(1);
    /// The call was not successful; the master may retry with different arguments.
    pub const Discard: Self = Self(2);
    /// The call failed; the instance can only be freed (or reset).
    pub const Error: Self = Self(3);
    /// The instance and possibly all others are corrupted.
    pub const Fatal: Self = Self(4);
    /// An asynchronous `fmi2DoStep` is still running.
    pub const Pending: Self = Self(5);

    /// The standard's name of this status (`"fmi2OK"` ...), or `"fmi2Status(<n>)"`.
    pub fn name(self) -> std::borrow::Cow<'static, str> {
        match self.0 {
            0 => "fmi2OK".into(),
            1 => "fmi2Warning".into(),
            2 => "fmi2Discard".into(),
            3 => "fmi2Error".into(),
            4 => "fmi2Fatal".into(),
            5 => "fmi2Pending".into(),
            n => format!("fmi2Status({n})").into(),
        }
    }
}

/// Kind of FMU asked for at `fmi2Instantiate` (`fmi2Type`).
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct fmi2Type(pub c_int);

impl fmi2Type {
    /// Model Exchange.
    pub const ModelExchange: Self = Self(0);
    /// Co-Simulation.
    pub const CoSimulation: Self = Self(1);
}

/// What `fmi2Get*Status` is asked about (`fmi2StatusKind`).
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct fmi2StatusKind(pub c_int);

impl fmi2StatusKind {
    /// Status of an asynchronous `fmi2DoStep`.
    pub const DoStepStatus: Self = Self(0);
    /// Description of a pending step.
    pub const PendingStatus: Self = Self(1);
    /// Time of the last successful step.
    pub const LastSuccessfulTime: Self = Self(2);
    /// Whether the slave wants to terminate.
    pub const Terminated: Self = Self(3);
}

/// `fmi2CallbackLogger`: `message` is a printf format, its arguments follow.
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    componentEnvironment: fmi2ComponentEnvironment,
    instanceName: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    ...
);
/// `fmi2CallbackAllocateMemory`: calloc-like.
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`: free-like.
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(obj: *mut c_void);
/// `fmi2StepFinished`: completion of an asynchronous step.
pub type fmi2StepFinished =
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status);

/// `fmi2CallbackFunctions`, passed by pointer to `fmi2Instantiate`.
///
/// Every pointer is nullable on the wire; the standard requires `logger`,
/// `allocateMemory` and `freeMemory`, and a careful slave checks them anyway.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    /// Logger.
    pub logger: Option<fmi2CallbackLogger>,
    /// Allocator.
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    /// Deallocator.
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    /// Asynchronous step completion (may be null).
    pub stepFinished: Option<fmi2StepFinished>,
    /// Passed back as the first argument of `logger` and `stepFinished`.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

// ---- Function pointer types, one per co-simulation API function (fmi2FunctionTypes.h).

/// `fmi2GetTypesPlatform`.
pub type fmi2GetTypesPlatformFn = unsafe extern "C" fn() -> *const c_char;
/// `fmi2GetVersion`.
pub type fmi2GetVersionFn = unsafe extern "C" fn() -> *const c_char;
/// `fmi2SetDebugLogging`.
pub type fmi2SetDebugLoggingFn = unsafe extern "C" fn(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status;
/// `fmi2Instantiate`.
pub type fmi2InstantiateFn = unsafe extern "C" fn(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component;
/// `fmi2FreeInstance`.
pub type fmi2FreeInstanceFn = unsafe extern "C" fn(c: fmi2Component);
/// `fmi2SetupExperiment`.
pub type fmi2SetupExperimentFn = unsafe extern "C" fn(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status;
/// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`, `fmi2Terminate`,
/// `fmi2Reset` and `fmi2CancelStep`: a component and nothing else.
pub type fmi2ComponentFn = unsafe extern "C" fn(c: fmi2Component) -> fmi2Status;
/// `fmi2GetReal`.
pub type fmi2GetRealFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status;
/// `fmi2GetInteger`.
pub type fmi2GetIntegerFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status;
/// `fmi2GetBoolean`.
pub type fmi2GetBooleanFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status;
/// `fmi2GetString`.
pub type fmi2GetStringFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status;
/// `fmi2SetReal`.
pub type fmi2SetRealFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status;
/// `fmi2SetInteger`.
pub type fmi2SetIntegerFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status;
/// `fmi2SetBoolean`.
pub type fmi2SetBooleanFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status;
/// `fmi2SetString`.
pub type fmi2SetStringFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status;
/// `fmi2GetFMUstate`.
pub type fmi2GetFMUstateFn =
    unsafe extern "C" fn(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2SetFMUstate`.
pub type fmi2SetFMUstateFn =
    unsafe extern "C" fn(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status;
/// `fmi2FreeFMUstate`.
pub type fmi2FreeFMUstateFn =
    unsafe extern "C" fn(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2SerializedFMUstateSize`.
pub type fmi2SerializedFMUstateSizeFn =
    unsafe extern "C" fn(c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize) -> fmi2Status;
/// `fmi2SerializeFMUstate`.
pub type fmi2SerializeFMUstateFn = unsafe extern "C" fn(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status;
/// `fmi2DeSerializeFMUstate`.
pub type fmi2DeSerializeFMUstateFn = unsafe extern "C" fn(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status;
/// `fmi2GetDirectionalDerivative`.
pub type fmi2GetDirectionalDerivativeFn = unsafe extern "C" fn(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status;
/// `fmi2SetRealInputDerivatives`.
pub type fmi2SetRealInputDerivativesFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status;
/// `fmi2GetRealOutputDerivatives`.
pub type fmi2GetRealOutputDerivativesFn = unsafe extern "C" fn(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status;
/// `fmi2DoStep`.
pub type fmi2DoStepFn = unsafe extern "C" fn(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status;
/// `fmi2GetStatus`.
pub type fmi2GetStatusFn =
    unsafe extern "C" fn(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
/// `fmi2GetRealStatus`.
pub type fmi2GetRealStatusFn =
    unsafe extern "C" fn(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status;
/// `fmi2GetIntegerStatus`.
pub type fmi2GetIntegerStatusFn = unsafe extern "C" fn(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status;
/// `fmi2GetBooleanStatus`.
pub type fmi2GetBooleanStatusFn = unsafe extern "C" fn(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status;
/// `fmi2GetStringStatus`.
pub type fmi2GetStringStatusFn =
    unsafe extern "C" fn(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status;

/// Names of every function of the FMI 2.0 co-simulation API (the common functions plus
/// the co-simulation ones), in the order of `fmi2Functions.h`. A slave exports all of them;
/// a master resolves all of them.
pub const COSIMULATION_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn function_names_are_unique_and_prefixed() {
        let mut names = COSIMULATION_FUNCTIONS.to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), COSIMULATION_FUNCTIONS.len());
        assert!(names.iter().all(|n| n.starts_with("fmi2")));
    }

    #[test]
    fn callback_struct_has_c_layout() {
        // Five pointers, no padding, as in fmi2FunctionTypes.h.
        assert_eq!(
            std::mem::size_of::<fmi2CallbackFunctions>(),
            5 * std::mem::size_of::<*const c_void>()
        );
        assert_eq!(
            std::mem::size_of::<fmi2Status>(),
            std::mem::size_of::<c_int>()
        );
    }

    #[test]
    fn status_names() {
        assert_eq!(fmi2Status::Discard.name(), "fmi2Discard");
        assert_eq!(fmi2Status(42).name(), "fmi2Status(42)");
    }
}
