//! An FMU's shared library, loaded with `libloading`, its FMI 2.0 co-simulation
//! functions resolved by name. The one place in the workspace that loads FMU binaries.

use std::ffi::{c_char, CStr};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use fmi2_sys::*;

use crate::error::{Error, Result};

/// The 34 FMI 2.0 co-simulation functions of one library, resolved by name.
///
/// Raw access for a master that needs it and for tests that call an FMU the way a
/// foreign master might (wrong sequences, null pointers): every call is `unsafe`, with
/// the contract of the FMI 2.0 standard. The pointers are valid while the
/// [`Library`] they came from is loaded.
#[allow(missing_docs)] // each field is the function of the same name, fmi2 + CamelCase
#[derive(Clone, Copy)]
pub struct Api {
    pub get_types_platform: fmi2GetTypesPlatformFn,
    pub get_version: fmi2GetVersionFn,
    pub set_debug_logging: fmi2SetDebugLoggingFn,
    pub instantiate: fmi2InstantiateFn,
    pub free_instance: fmi2FreeInstanceFn,
    pub setup_experiment: fmi2SetupExperimentFn,
    pub enter_initialization_mode: fmi2ComponentFn,
    pub exit_initialization_mode: fmi2ComponentFn,
    pub terminate: fmi2ComponentFn,
    pub reset: fmi2ComponentFn,
    pub get_real: fmi2GetRealFn,
    pub get_integer: fmi2GetIntegerFn,
    pub get_boolean: fmi2GetBooleanFn,
    pub get_string: fmi2GetStringFn,
    pub set_real: fmi2SetRealFn,
    pub set_integer: fmi2SetIntegerFn,
    pub set_boolean: fmi2SetBooleanFn,
    pub set_string: fmi2SetStringFn,
    pub get_fmu_state: fmi2GetFMUstateFn,
    pub set_fmu_state: fmi2SetFMUstateFn,
    pub free_fmu_state: fmi2FreeFMUstateFn,
    pub serialized_fmu_state_size: fmi2SerializedFMUstateSizeFn,
    pub serialize_fmu_state: fmi2SerializeFMUstateFn,
    pub deserialize_fmu_state: fmi2DeSerializeFMUstateFn,
    pub get_directional_derivative: fmi2GetDirectionalDerivativeFn,
    pub set_real_input_derivatives: fmi2SetRealInputDerivativesFn,
    pub get_real_output_derivatives: fmi2GetRealOutputDerivativesFn,
    pub do_step: fmi2DoStepFn,
    pub cancel_step: fmi2ComponentFn,
    pub get_status: fmi2GetStatusFn,
    pub get_real_status: fmi2GetRealStatusFn,
    pub get_integer_status: fmi2GetIntegerStatusFn,
    pub get_boolean_status: fmi2GetBooleanStatusFn,
    pub get_string_status: fmi2GetStringStatusFn,
}

/// A loaded FMU binary with all its FMI 2.0 co-simulation functions resolved.
pub struct Library {
    pub(crate) api: Api,
    path: PathBuf,
    // Dropped last: the function pointers above point into it.
    _lib: libloading::Library,
}

impl std::fmt::Debug for Library {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Library").field("path", &self.path).finish()
    }
}

impl Library {
    /// Loads the shared library at `path` and resolves every FMI 2.0 co-simulation
    /// function; a missing one is an error naming it.
    pub fn load(path: &Path) -> Result<Arc<Self>> {
        // SAFETY: loading a library runs its initializers; an FMU binary is foreign code
        // the user chose to run, which is the purpose of this program.
        let lib = unsafe { libloading::Library::new(path) }.map_err(|e| Error::LoadLibrary {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        macro_rules! sym {
            ($name:literal, $ty:ty) => {{
                // SAFETY: the symbol is declared by the FMI 2.0 standard with exactly the
                // signature `$ty` (from fmi2-sys, transcribed from fmi2FunctionTypes.h).
                let s: std::result::Result<libloading::Symbol<$ty>, _> =
                    unsafe { lib.get(concat!($name, "\0").as_bytes()) };
                *s.map_err(|_| Error::MissingFunction {
                    path: path.to_owned(),
                    function: $name.to_owned(),
                })?
            }};
        }
        let api = Api {
            get_types_platform: sym!("fmi2GetTypesPlatform", fmi2GetTypesPlatformFn),
            get_version: sym!("fmi2GetVersion", fmi2GetVersionFn),
            set_debug_logging: sym!("fmi2SetDebugLogging", fmi2SetDebugLoggingFn),
            instantiate: sym!("fmi2Instantiate", fmi2InstantiateFn),
            free_instance: sym!("fmi2FreeInstance", fmi2FreeInstanceFn),
            setup_experiment: sym!("fmi2SetupExperiment", fmi2SetupExperimentFn),
            enter_initialization_mode: sym!("fmi2EnterInitializationMode", fmi2ComponentFn),
            exit_initialization_mode: sym!("fmi2ExitInitializationMode", fmi2ComponentFn),
            terminate: sym!("fmi2Terminate", fmi2ComponentFn),
            reset: sym!("fmi2Reset", fmi2ComponentFn),
            get_real: sym!("fmi2GetReal", fmi2GetRealFn),
            get_integer: sym!("fmi2GetInteger", fmi2GetIntegerFn),
            get_boolean: sym!("fmi2GetBoolean", fmi2GetBooleanFn),
            get_string: sym!("fmi2GetString", fmi2GetStringFn),
            set_real: sym!("fmi2SetReal", fmi2SetRealFn),
            set_integer: sym!("fmi2SetInteger", fmi2SetIntegerFn),
            set_boolean: sym!("fmi2SetBoolean", fmi2SetBooleanFn),
            set_string: sym!("fmi2SetString", fmi2SetStringFn),
            get_fmu_state: sym!("fmi2GetFMUstate", fmi2GetFMUstateFn),
            set_fmu_state: sym!("fmi2SetFMUstate", fmi2SetFMUstateFn),
            free_fmu_state: sym!("fmi2FreeFMUstate", fmi2FreeFMUstateFn),
            serialized_fmu_state_size: sym!(
                "fmi2SerializedFMUstateSize",
                fmi2SerializedFMUstateSizeFn
            ),
            serialize_fmu_state: sym!("fmi2SerializeFMUstate", fmi2SerializeFMUstateFn),
            deserialize_fmu_state: sym!("fmi2DeSerializeFMUstate", fmi2DeSerializeFMUstateFn),
            get_directional_derivative: sym!(
                "fmi2GetDirectionalDerivative",
                fmi2GetDirectionalDerivativeFn
            ),
            set_real_input_derivatives: sym!(
                "fmi2SetRealInputDerivatives",
                fmi2SetRealInputDerivativesFn
            ),
            get_real_output_derivatives: sym!(
                "fmi2GetRealOutputDerivatives",
                fmi2GetRealOutputDerivativesFn
            ),
            do_step: sym!("fmi2DoStep", fmi2DoStepFn),
            cancel_step: sym!("fmi2CancelStep", fmi2ComponentFn),
            get_status: sym!("fmi2GetStatus", fmi2GetStatusFn),
            get_real_status: sym!("fmi2GetRealStatus", fmi2GetRealStatusFn),
            get_integer_status: sym!("fmi2GetIntegerStatus", fmi2GetIntegerStatusFn),
            get_boolean_status: sym!("fmi2GetBooleanStatus", fmi2GetBooleanStatusFn),
            get_string_status: sym!("fmi2GetStringStatus", fmi2GetStringStatusFn),
        };
        Ok(Arc::new(Self {
            api,
            path: path.to_owned(),
            _lib: lib,
        }))
    }

    /// The resolved functions, for raw calls (see [`Api`]).
    pub fn api(&self) -> &Api {
        &self.api
    }

    /// Path of the loaded library.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `fmi2GetTypesPlatform`.
    pub fn types_platform(&self) -> String {
        // SAFETY: takes no arguments and returns a static NUL-terminated string (or NULL
        // from a broken FMU, handled by `owned`).
        owned(unsafe { (self.api.get_types_platform)() })
    }

    /// `fmi2GetVersion`.
    pub fn version(&self) -> String {
        // SAFETY: as for `types_platform`.
        owned(unsafe { (self.api.get_version)() })
    }
}

/// Copies a C string the FMU owns (NULL gives the empty string).
pub(crate) fn owned(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU returns a NUL-terminated string valid until its next call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}
