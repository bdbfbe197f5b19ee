//! The FMI 2.0 co-simulation slave side, written once for every model of the project.
//!
//! A model crate provides three things and nothing FMI-specific beyond them:
//!
//! 1. its variables, declared once with [`variables!`]: from that one list come the Rust
//!    struct the model code reads and writes, the get/set dispatch by value reference, the
//!    GUID and `modelDescription.xml`;
//! 2. an implementation of [`Model`]: a handful of hooks (`new`, `exit_initialization`,
//!    `calculate_values`, `do_step`, `save_state`/`restore_state`) plus a [`ModelInfo`];
//! 3. in its cdylib crate, one line: `fmi2_slave::export_fmu!(path::to::Model);`, which
//!    exports the 34 functions of the co-simulation API with the C ABI.
//!
//! The framework does the rest: the standard's state machine (one check at the entry of
//! each function, naming the function and the state when refused), value-reference and
//! NaN checks, the set rules by causality and variability, GUID and fmuType checks at
//! instantiation, null pointers, components that are checked handles (a freed, doubly
//! freed or invented `fmi2Component` is refused, never dereferenced; see [`component`]),
//! panics caught at the boundary, fmi2Reset, debug logging
//! with the standard categories, FMU state get/set/free and a versioned, checked
//! serialization. [`example`] is a complete model in one file, the place to start.
//!
//! Module map: [`variables`](mod@variables) (the table and its macro), [`model`] (the trait), [`state`]
//! (state machine masks), [`instance`] (one FMU instance, safe Rust), [`ffi`] (the only
//! module with `unsafe` pointer handling), [`component`] (what an `fmi2Component` is:
//! a checked handle into a registry of instances), [`fmu_state`] (saved and serialized states),
//! [`xml`], [`guid`](mod@guid), [`units`], [`logging`], [`state_io`] (the byte format), [`state_record`] (records derived from a model's types).
#![warn(missing_docs)]

pub mod component;
pub mod example;
pub mod ffi;
pub mod fmu_state;
pub mod guid;
pub mod instance;
pub mod logging;
pub mod model;
pub mod state;
pub mod state_io;
pub mod state_record;
pub mod units;
pub mod variables;
pub mod xml;

/// The FMI 2.0 C types (re-exported for the export macro and for tests).
pub use fmi2_sys as sys;

pub use guid::guid;
pub use instance::Instance;
pub use logging::{LogCategory, Logger};
pub use model::{Context, DefaultExperiment, Mode, Model, ModelError, ModelInfo, Severity};
pub use state_io::{Field, StateError, StateReader, StateWriter};
pub use variables::{Causality, Initial, Value, VarType, Variability, Variable, Variables};
pub use xml::model_description_xml;

/// Exports the FMI 2.0 co-simulation API for one model type: all 34 functions of
/// [`fmi2_sys::COSIMULATION_FUNCTIONS`], `#[no_mangle] extern "C"`, each forwarding to
/// [`ffi`]. Invoke it once, at the root of a `cdylib` crate:
///
/// ```ignore
/// fmi2_slave::export_fmu!(controller_model::ControllerModel);
/// ```
///
/// The signatures are checked against the `fmi2-sys` function-pointer types at compile
/// time.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        const _: () = {
            use $crate::sys::*;
            // Compile-time proof that every export has the standard's signature.
            const _: fmi2GetTypesPlatformFn = fmi2GetTypesPlatform;
            const _: fmi2GetVersionFn = fmi2GetVersion;
            const _: fmi2SetDebugLoggingFn = fmi2SetDebugLogging;
            const _: fmi2InstantiateFn = fmi2Instantiate;
            const _: fmi2FreeInstanceFn = fmi2FreeInstance;
            const _: fmi2SetupExperimentFn = fmi2SetupExperiment;
            const _: fmi2ComponentFn = fmi2EnterInitializationMode;
            const _: fmi2ComponentFn = fmi2ExitInitializationMode;
            const _: fmi2ComponentFn = fmi2Terminate;
            const _: fmi2ComponentFn = fmi2Reset;
            const _: fmi2GetRealFn = fmi2GetReal;
            const _: fmi2GetIntegerFn = fmi2GetInteger;
            const _: fmi2GetBooleanFn = fmi2GetBoolean;
            const _: fmi2GetStringFn = fmi2GetString;
            const _: fmi2SetRealFn = fmi2SetReal;
            const _: fmi2SetIntegerFn = fmi2SetInteger;
            const _: fmi2SetBooleanFn = fmi2SetBoolean;
            const _: fmi2SetStringFn = fmi2SetString;
            const _: fmi2GetFMUstateFn = fmi2GetFMUstate;
            const _: fmi2SetFMUstateFn = fmi2SetFMUstate;
            const _: fmi2FreeFMUstateFn = fmi2FreeFMUstate;
            const _: fmi2SerializedFMUstateSizeFn = fmi2SerializedFMUstateSize;
            const _: fmi2SerializeFMUstateFn = fmi2SerializeFMUstate;
            const _: fmi2DeSerializeFMUstateFn = fmi2DeSerializeFMUstate;
            const _: fmi2GetDirectionalDerivativeFn = fmi2GetDirectionalDerivative;
            const _: fmi2SetRealInputDerivativesFn = fmi2SetRealInputDerivatives;
            const _: fmi2GetRealOutputDerivativesFn = fmi2GetRealOutputDerivatives;
            const _: fmi2DoStepFn = fmi2DoStep;
            const _: fmi2ComponentFn = fmi2CancelStep;
            const _: fmi2GetStatusFn = fmi2GetStatus;
            const _: fmi2GetRealStatusFn = fmi2GetRealStatus;
            const _: fmi2GetIntegerStatusFn = fmi2GetIntegerStatus;
            const _: fmi2GetBooleanStatusFn = fmi2GetBooleanStatus;
            const _: fmi2GetStringStatusFn = fmi2GetStringStatus;
        };

        /// `fmi2GetTypesPlatform`.
        #[no_mangle]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
            $crate::ffi::get_types_platform()
        }

        /// `fmi2GetVersion`.
        #[no_mangle]
        pub extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
            $crate::ffi::get_version()
        }

        /// `fmi2SetDebugLogging`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: $crate::sys::fmi2Component,
            logging_on: $crate::sys::fmi2Boolean,
            n_categories: usize,
            categories: *const $crate::sys::fmi2String,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe {
                $crate::ffi::set_debug_logging::<$model>(c, logging_on, n_categories, categories)
            }
        }

        /// `fmi2Instantiate`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: $crate::sys::fmi2String,
            fmu_type: $crate::sys::fmi2Type,
            fmu_guid: $crate::sys::fmi2String,
            fmu_resource_location: $crate::sys::fmi2String,
            functions: *const $crate::sys::fmi2CallbackFunctions,
            visible: $crate::sys::fmi2Boolean,
            logging_on: $crate::sys::fmi2Boolean,
        ) -> $crate::sys::fmi2Component {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe {
                $crate::ffi::instantiate::<$model>(
                    instance_name,
                    fmu_type,
                    fmu_guid,
                    fmu_resource_location,
                    functions,
                    visible,
                    logging_on,
                )
            }
        }

        /// `fmi2FreeInstance`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeInstance(c: $crate::sys::fmi2Component) {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::free_instance::<$model>(c) }
        }

        /// `fmi2SetupExperiment`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: $crate::sys::fmi2Component,
            tolerance_defined: $crate::sys::fmi2Boolean,
            tolerance: $crate::sys::fmi2Real,
            start_time: $crate::sys::fmi2Real,
            stop_time_defined: $crate::sys::fmi2Boolean,
            stop_time: $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe {
                $crate::ffi::setup_experiment::<$model>(
                    c,
                    tolerance_defined,
                    tolerance,
                    start_time,
                    stop_time_defined,
                    stop_time,
                )
            }
        }

        $crate::__fmi2_component_fn!(
            $model,
            fmi2EnterInitializationMode,
            enter_initialization_mode
        );
        $crate::__fmi2_component_fn!($model, fmi2ExitInitializationMode, exit_initialization_mode);
        $crate::__fmi2_component_fn!($model, fmi2Terminate, terminate);
        $crate::__fmi2_component_fn!($model, fmi2Reset, reset);
        $crate::__fmi2_component_fn!($model, fmi2CancelStep, cancel_step);

        $crate::__fmi2_get_fn!($model, fmi2GetReal, get_real, $crate::sys::fmi2Real);
        $crate::__fmi2_get_fn!(
            $model,
            fmi2GetInteger,
            get_integer,
            $crate::sys::fmi2Integer
        );
        $crate::__fmi2_get_fn!(
            $model,
            fmi2GetBoolean,
            get_boolean,
            $crate::sys::fmi2Boolean
        );
        $crate::__fmi2_get_fn!($model, fmi2GetString, get_string, $crate::sys::fmi2String);
        $crate::__fmi2_set_fn!($model, fmi2SetReal, set_real, $crate::sys::fmi2Real);
        $crate::__fmi2_set_fn!(
            $model,
            fmi2SetInteger,
            set_integer,
            $crate::sys::fmi2Integer
        );
        $crate::__fmi2_set_fn!(
            $model,
            fmi2SetBoolean,
            set_boolean,
            $crate::sys::fmi2Boolean
        );
        $crate::__fmi2_set_fn!($model, fmi2SetString, set_string, $crate::sys::fmi2String);

        /// `fmi2GetFMUstate`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: $crate::sys::fmi2Component,
            state: *mut $crate::sys::fmi2FMUstate,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::get_fmu_state::<$model>(c, state) }
        }

        /// `fmi2SetFMUstate`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetFMUstate(
            c: $crate::sys::fmi2Component,
            state: $crate::sys::fmi2FMUstate,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::set_fmu_state::<$model>(c, state) }
        }

        /// `fmi2FreeFMUstate`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: $crate::sys::fmi2Component,
            state: *mut $crate::sys::fmi2FMUstate,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::free_fmu_state::<$model>(c, state) }
        }

        /// `fmi2SerializedFMUstateSize`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: $crate::sys::fmi2Component,
            state: $crate::sys::fmi2FMUstate,
            size: *mut usize,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::serialized_fmu_state_size::<$model>(c, state, size) }
        }

        /// `fmi2SerializeFMUstate`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: $crate::sys::fmi2Component,
            state: $crate::sys::fmi2FMUstate,
            bytes: *mut $crate::sys::fmi2Byte,
            size: usize,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::serialize_fmu_state::<$model>(c, state, bytes, size) }
        }

        /// `fmi2DeSerializeFMUstate`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: $crate::sys::fmi2Component,
            bytes: *const $crate::sys::fmi2Byte,
            size: usize,
            state: *mut $crate::sys::fmi2FMUstate,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::deserialize_fmu_state::<$model>(c, bytes, size, state) }
        }

        /// `fmi2GetDirectionalDerivative` (not provided: answers fmi2Error).
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: $crate::sys::fmi2Component,
            unknowns: *const $crate::sys::fmi2ValueReference,
            n_unknowns: usize,
            knowns: *const $crate::sys::fmi2ValueReference,
            n_knowns: usize,
            dv_known: *const $crate::sys::fmi2Real,
            dv_unknown: *mut $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            let _ = (unknowns, n_unknowns, knowns, n_knowns, dv_known, dv_unknown);
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::get_directional_derivative::<$model>(c) }
        }

        /// `fmi2SetRealInputDerivatives` (not provided: answers fmi2Error).
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            order: *const $crate::sys::fmi2Integer,
            value: *const $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            let _ = (vr, nvr, order, value);
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::set_real_input_derivatives::<$model>(c) }
        }

        /// `fmi2GetRealOutputDerivatives` (not provided: answers fmi2Error).
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            order: *const $crate::sys::fmi2Integer,
            value: *mut $crate::sys::fmi2Real,
        ) -> $crate::sys::fmi2Status {
            let _ = (vr, nvr, order, value);
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::get_real_output_derivatives::<$model>(c) }
        }

        /// `fmi2DoStep`.
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see [`fmi2_slave::ffi`].
        #[no_mangle]
        pub unsafe extern "C" fn fmi2DoStep(
            c: $crate::sys::fmi2Component,
            current_communication_point: $crate::sys::fmi2Real,
            communication_step_size: $crate::sys::fmi2Real,
            no_set_prior: $crate::sys::fmi2Boolean,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe {
                $crate::ffi::do_step::<$model>(
                    c,
                    current_communication_point,
                    communication_step_size,
                    no_set_prior,
                )
            }
        }

        $crate::__fmi2_status_fn!($model, fmi2GetStatus, get_status, $crate::sys::fmi2Status);
        $crate::__fmi2_status_fn!(
            $model,
            fmi2GetRealStatus,
            get_real_status,
            $crate::sys::fmi2Real
        );
        $crate::__fmi2_status_fn!(
            $model,
            fmi2GetIntegerStatus,
            get_integer_status,
            $crate::sys::fmi2Integer
        );
        $crate::__fmi2_status_fn!(
            $model,
            fmi2GetBooleanStatus,
            get_boolean_status,
            $crate::sys::fmi2Boolean
        );
        $crate::__fmi2_status_fn!(
            $model,
            fmi2GetStringStatus,
            get_string_status,
            $crate::sys::fmi2String
        );
    };
}

/// One exported function taking only the component (used by [`export_fmu!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_component_fn {
    ($model:ty, $name:ident, $target:ident) => {
        #[doc = ::std::concat!("`", ::std::stringify!($name), "`.")]
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see `fmi2_slave::ffi`.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: $crate::sys::fmi2Component) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::$target::<$model>(c) }
        }
    };
}

/// One exported fmi2Get<Type> (used by [`export_fmu!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_get_fn {
    ($model:ty, $name:ident, $target:ident, $t:ty) => {
        #[doc = ::std::concat!("`", ::std::stringify!($name), "`.")]
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see `fmi2_slave::ffi`.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            value: *mut $t,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::$target::<$model>(c, vr, nvr, value) }
        }
    };
}

/// One exported fmi2Set<Type> (used by [`export_fmu!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_set_fn {
    ($model:ty, $name:ident, $target:ident, $t:ty) => {
        #[doc = ::std::concat!("`", ::std::stringify!($name), "`.")]
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see `fmi2_slave::ffi`.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: $crate::sys::fmi2Component,
            vr: *const $crate::sys::fmi2ValueReference,
            nvr: usize,
            value: *const $t,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::$target::<$model>(c, vr, nvr, value) }
        }
    };
}

/// One exported fmi2Get<Type>Status (used by [`export_fmu!`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_status_fn {
    ($model:ty, $name:ident, $target:ident, $t:ty) => {
        #[doc = ::std::concat!("`", ::std::stringify!($name), "`.")]
        ///
        /// # Safety
        /// As the FMI 2.0 standard requires of the caller; see `fmi2_slave::ffi`.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: $crate::sys::fmi2Component,
            kind: $crate::sys::fmi2StatusKind,
            value: *mut $t,
        ) -> $crate::sys::fmi2Status {
            // SAFETY: forwarded unchanged; the callee checks every pointer.
            unsafe { $crate::ffi::$target::<$model>(c, kind, value) }
        }
    };
}
