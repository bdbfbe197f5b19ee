//! One FMU binary loaded with `libloading`, its 34 functions resolved by name.

use std::path::Path;

use fmi2_sys::*;
use libloading::Library;

/// The co-simulation API of one loaded binary.
#[allow(missing_docs)] // each field is the function of the same name
pub struct Lib {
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
    // Declared last so the functions above are dropped (they are plain pointers) before
    // the library is unloaded.
    _lib: Library,
}

macro_rules! sym {
    ($lib:expr, $name:literal) => {{
        // SAFETY: the symbol is an FMI 2.0 function whose type is the fmi2-sys typedef the
        // field declares; the pointer is used only while `_lib` keeps the library loaded.
        let s = unsafe { $lib.get(concat!($name, "\0").as_bytes()) }
            .map_err(|e| format!("{}: {e}", $name))?;
        *s
    }};
}

impl Lib {
    /// Loads the binary and resolves every function; the error names the missing one.
    pub fn load(path: &Path) -> Result<Lib, String> {
        // SAFETY: loading runs the library's initialisers; our FMUs have none beyond the
        // Rust runtime's.
        let lib = unsafe { Library::new(path) }.map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(Lib {
            get_types_platform: sym!(lib, "fmi2GetTypesPlatform"),
            get_version: sym!(lib, "fmi2GetVersion"),
            set_debug_logging: sym!(lib, "fmi2SetDebugLogging"),
            instantiate: sym!(lib, "fmi2Instantiate"),
            free_instance: sym!(lib, "fmi2FreeInstance"),
            setup_experiment: sym!(lib, "fmi2SetupExperiment"),
            enter_initialization_mode: sym!(lib, "fmi2EnterInitializationMode"),
            exit_initialization_mode: sym!(lib, "fmi2ExitInitializationMode"),
            terminate: sym!(lib, "fmi2Terminate"),
            reset: sym!(lib, "fmi2Reset"),
            get_real: sym!(lib, "fmi2GetReal"),
            get_integer: sym!(lib, "fmi2GetInteger"),
            get_boolean: sym!(lib, "fmi2GetBoolean"),
            get_string: sym!(lib, "fmi2GetString"),
            set_real: sym!(lib, "fmi2SetReal"),
            set_integer: sym!(lib, "fmi2SetInteger"),
            set_boolean: sym!(lib, "fmi2SetBoolean"),
            set_string: sym!(lib, "fmi2SetString"),
            get_fmu_state: sym!(lib, "fmi2GetFMUstate"),
            set_fmu_state: sym!(lib, "fmi2SetFMUstate"),
            free_fmu_state: sym!(lib, "fmi2FreeFMUstate"),
            serialized_fmu_state_size: sym!(lib, "fmi2SerializedFMUstateSize"),
            serialize_fmu_state: sym!(lib, "fmi2SerializeFMUstate"),
            deserialize_fmu_state: sym!(lib, "fmi2DeSerializeFMUstate"),
            get_directional_derivative: sym!(lib, "fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: sym!(lib, "fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: sym!(lib, "fmi2GetRealOutputDerivatives"),
            do_step: sym!(lib, "fmi2DoStep"),
            cancel_step: sym!(lib, "fmi2CancelStep"),
            get_status: sym!(lib, "fmi2GetStatus"),
            get_real_status: sym!(lib, "fmi2GetRealStatus"),
            get_integer_status: sym!(lib, "fmi2GetIntegerStatus"),
            get_boolean_status: sym!(lib, "fmi2GetBooleanStatus"),
            get_string_status: sym!(lib, "fmi2GetStringStatus"),
            _lib: lib,
        })
    }
}
