//! The callbacks an FMU gets at `fmi2Instantiate`: its (variadic, printf-like) logger,
//! and the C library's `calloc`/`free` as memory functions.
//!
//! Stable Rust cannot define a variadic function, so the logger is a C shim
//! (`csrc/logger.c`) that formats the message with `vsnprintf`, whatever the format and
//! arguments, and hands the finished text to a [`Logger`]: the orchestrator's log sink,
//! a test's recording log. [`Callbacks`] owns what the FMU may keep pointers to until
//! `fmi2FreeInstance`; an [`Instance`](crate::Instance) holds one, and a test calling the
//! raw [`Api`](crate::Api) passes [`Callbacks::functions`] itself.

use std::ffi::{c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;

use fmi2_sys::*;

/// Receives every message an instance logs, already formatted.
pub trait Logger: Send + Sync {
    /// One message. Runs inside the FMU's call: it must not panic (a panic is caught
    /// and dropped, never unwound into the FMU) and should be quick.
    fn message(&self, instance: &str, status: fmi2Status, category: &str, text: &str);

    /// The last few messages of `instance`, oldest first, for an error report (a
    /// logger that keeps none returns nothing).
    fn recent(&self, _instance: &str) -> Vec<String> {
        Vec::new()
    }
}

extern "C" {
    /// The variadic logger, in C (`csrc/logger.c`): formats, then calls `LogEnv::sink`.
    fn fmi2_host_logger(
        env: fmi2ComponentEnvironment,
        instance: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
    fn calloc(nobj: usize, size: usize) -> *mut c_void;
    fn free(obj: *mut c_void);
}

/// `fmi2CallbackAllocateMemory`: the C library's calloc.
unsafe extern "C" fn allocate_memory(nobj: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc accepts any sizes and returns NULL on failure, as the FMU expects.
    unsafe { calloc(nobj, size) }
}

/// `fmi2CallbackFreeMemory`: the C library's free.
unsafe extern "C" fn free_memory(obj: *mut c_void) {
    // SAFETY: the FMU passes back a pointer it got from `allocate_memory` (or NULL).
    unsafe { free(obj) }
}

/// What the component environment pointer of an instance points to. `repr(C)` with the
/// sink first: the C shim reads that field (see `exo_log_env` in `csrc/logger.c`).
#[repr(C)]
struct LogEnv {
    sink: unsafe extern "C" fn(*mut c_void, fmi2String, c_int, fmi2String, fmi2String),
    logger: Arc<dyn Logger>,
    instance: String,
}

/// Called by the C shim with the formatted message.
unsafe extern "C" fn log_sink(
    env: *mut c_void,
    instance: fmi2String,
    status: c_int,
    category: fmi2String,
    message: fmi2String,
) {
    let text = |p: fmi2String| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings valid for the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // No panic may unwind into the FMU's C code.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: env is the `LogEnv` of a live `Callbacks`, which the FMU may use only
        // until fmi2FreeInstance, before the `Callbacks` is dropped.
        let env = unsafe { (env as *const LogEnv).as_ref() };
        let (instance, category, message) = (text(instance), text(category), text(message));
        match env {
            Some(env) => {
                // An FMU that passes no name is named by the one it was given.
                let name = if instance.is_empty() {
                    &env.instance
                } else {
                    &instance
                };
                env.logger
                    .message(name, fmi2Status(status), &category, &message)
            }
            None => eprintln!("[{instance}] status {status} [{category}] {message}"),
        }
    }));
}

/// The callback functions of one instance and the environment they log into. Boxed, so
/// the pointers the FMU keeps stay valid wherever this value moves; it must outlive the
/// instance (until its `fmi2FreeInstance` returned).
pub struct Callbacks {
    functions: Box<fmi2CallbackFunctions>,
    // The pointee of `functions.componentEnvironment`.
    _env: Box<LogEnv>,
}

impl std::fmt::Debug for Callbacks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Callbacks")
            .field("instance", &self._env.instance)
            .finish()
    }
}

// SAFETY: a `Callbacks` is never changed after `new`. Its one raw pointer
// (`componentEnvironment`) points into its own boxed `LogEnv`, which moves with it and
// whose fields are `Send + Sync` (a function pointer, an `Arc<dyn Logger>` of a
// `Send + Sync` logger, a `String`); the FMU reads it only through `log_sink`, by shared
// reference.
unsafe impl Send for Callbacks {}
// SAFETY: as for Send: shared access only reads.
unsafe impl Sync for Callbacks {}

impl Callbacks {
    /// Callbacks whose logger sends the messages of `instance` to `logger`, with the C
    /// library's calloc and free as memory functions.
    pub fn new(logger: Arc<dyn Logger>, instance: &str) -> Self {
        let mut env = Box::new(LogEnv {
            sink: log_sink,
            logger,
            instance: instance.to_owned(),
        });
        let functions = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi2_host_logger),
            allocateMemory: Some(allocate_memory),
            freeMemory: Some(free_memory),
            stepFinished: None,
            componentEnvironment: (&mut *env as *mut LogEnv).cast(),
        });
        Self {
            functions,
            _env: env,
        }
    }

    /// The struct to pass to `fmi2Instantiate`.
    pub fn functions(&self) -> &fmi2CallbackFunctions {
        &self.functions
    }

    /// The logger alone, as the standard's function type, with the environment it
    /// needs ([`Self::environment`]): for code that builds its own callbacks struct.
    pub fn logger(&self) -> fmi2CallbackLogger {
        fmi2_host_logger
    }

    /// The component environment [`Self::logger`] must be called with.
    pub fn environment(&self) -> fmi2ComponentEnvironment {
        self.functions.componentEnvironment
    }
}
