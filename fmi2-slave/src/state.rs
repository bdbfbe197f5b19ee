//! The FMI 2.0 co-simulation state machine as bit masks: each [`Function`] names the
//! states it may be called in ([`Function::allowed`]), and [`Instance`] checks that mask
//! once, at the entry of every call.
//!
//! [`Instance`]: crate::Instance

use std::fmt;

/// One state of the co-simulation state machine (a single bit).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct State(u16);

/// A set of states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StateMask(u16);

impl State {
    /// After fmi2Instantiate (or fmi2Reset).
    pub const INSTANTIATED: State = State(1 << 0);
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    pub const INITIALIZATION_MODE: State = State(1 << 1);
    /// Step mode, no step running (after init, or after a successful step).
    pub const STEP_COMPLETE: State = State(1 << 2);
    /// An asynchronous step is running (never entered: canRunAsynchronuously=false).
    pub const STEP_IN_PROGRESS: State = State(1 << 3);
    /// The last fmi2DoStep returned fmi2Discard.
    pub const STEP_FAILED: State = State(1 << 4);
    /// fmi2CancelStep was called (never entered).
    pub const STEP_CANCELED: State = State(1 << 5);
    /// After fmi2Terminate.
    pub const TERMINATED: State = State(1 << 6);
    /// A call returned fmi2Error.
    pub const ERROR: State = State(1 << 7);
    /// A call returned fmi2Fatal.
    pub const FATAL: State = State(1 << 8);

    const ALL: [State; 9] = [
        State::INSTANTIATED,
        State::INITIALIZATION_MODE,
        State::STEP_COMPLETE,
        State::STEP_IN_PROGRESS,
        State::STEP_FAILED,
        State::STEP_CANCELED,
        State::TERMINATED,
        State::ERROR,
        State::FATAL,
    ];

    /// The standard's name of the state (`"stepComplete"` ...).
    pub fn name(self) -> &'static str {
        match self {
            State::INSTANTIATED => "instantiated",
            State::INITIALIZATION_MODE => "initializationMode",
            State::STEP_COMPLETE => "stepComplete",
            State::STEP_IN_PROGRESS => "stepInProgress",
            State::STEP_FAILED => "stepFailed",
            State::STEP_CANCELED => "stepCanceled",
            State::TERMINATED => "terminated",
            State::ERROR => "error",
            State::FATAL => "fatal",
            _ => "invalid",
        }
    }

    /// The bit of this state, for serialization.
    pub fn bits(self) -> u16 {
        self.0
    }

    /// The state of a bit pattern written by [`State::bits`], if it is one.
    pub fn from_bits(bits: u16) -> Option<State> {
        Self::ALL.into_iter().find(|s| s.0 == bits)
    }

    /// Whether this state is in `mask`.
    pub fn is_in(self, mask: StateMask) -> bool {
        self.0 & mask.0 != 0
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl StateMask {
    /// No state.
    pub const NONE: StateMask = StateMask(0);

    /// The union of these states.
    pub const fn of(states: &[State]) -> StateMask {
        let mut bits = 0;
        let mut k = 0;
        while k < states.len() {
            bits |= states[k].0;
            k += 1;
        }
        StateMask(bits)
    }

    /// Names of the states in the mask, for messages (`"instantiated, stepComplete"`).
    pub fn names(self) -> String {
        let v: Vec<&str> = State::ALL
            .iter()
            .filter(|s| s.is_in(self))
            .map(|s| s.name())
            .collect();
        if v.is_empty() {
            "no state".into()
        } else {
            v.join(", ")
        }
    }
}

use State as S;

/// Every state in which the instance exists and is not fatal.
const ALIVE: StateMask = StateMask::of(&[
    S::INSTANTIATED,
    S::INITIALIZATION_MODE,
    S::STEP_COMPLETE,
    S::STEP_IN_PROGRESS,
    S::STEP_FAILED,
    S::STEP_CANCELED,
    S::TERMINATED,
    S::ERROR,
]);
/// fmi2FreeInstance, fmi2Reset and the FMU-state functions (not while a step runs).
const ALIVE_IDLE: StateMask = StateMask::of(&[
    S::INSTANTIATED,
    S::INITIALIZATION_MODE,
    S::STEP_COMPLETE,
    S::STEP_FAILED,
    S::STEP_CANCELED,
    S::TERMINATED,
    S::ERROR,
]);
/// fmi2Get{Real,Integer,Boolean,String}.
const GETTABLE: StateMask = StateMask::of(&[
    S::INITIALIZATION_MODE,
    S::STEP_COMPLETE,
    S::STEP_FAILED,
    S::STEP_CANCELED,
    S::TERMINATED,
    S::ERROR,
]);
/// fmi2Set{Real,Integer,Boolean,String} (the variable decides further, see
/// [`crate::instance`]).
const SETTABLE: StateMask =
    StateMask::of(&[S::INSTANTIATED, S::INITIALIZATION_MODE, S::STEP_COMPLETE]);

/// Every function of the co-simulation API that takes an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)] // each variant is the function of the same name
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl Function {
    /// The C name (`"fmi2DoStep"`).
    pub fn name(self) -> &'static str {
        use Function as F;
        match self {
            F::SetDebugLogging => "fmi2SetDebugLogging",
            F::FreeInstance => "fmi2FreeInstance",
            F::SetupExperiment => "fmi2SetupExperiment",
            F::EnterInitializationMode => "fmi2EnterInitializationMode",
            F::ExitInitializationMode => "fmi2ExitInitializationMode",
            F::Terminate => "fmi2Terminate",
            F::Reset => "fmi2Reset",
            F::GetReal => "fmi2GetReal",
            F::GetInteger => "fmi2GetInteger",
            F::GetBoolean => "fmi2GetBoolean",
            F::GetString => "fmi2GetString",
            F::SetReal => "fmi2SetReal",
            F::SetInteger => "fmi2SetInteger",
            F::SetBoolean => "fmi2SetBoolean",
            F::SetString => "fmi2SetString",
            F::GetFMUstate => "fmi2GetFMUstate",
            F::SetFMUstate => "fmi2SetFMUstate",
            F::FreeFMUstate => "fmi2FreeFMUstate",
            F::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            F::SerializeFMUstate => "fmi2SerializeFMUstate",
            F::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            F::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            F::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            F::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            F::DoStep => "fmi2DoStep",
            F::CancelStep => "fmi2CancelStep",
            F::GetStatus => "fmi2GetStatus",
            F::GetRealStatus => "fmi2GetRealStatus",
            F::GetIntegerStatus => "fmi2GetIntegerStatus",
            F::GetBooleanStatus => "fmi2GetBooleanStatus",
            F::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states this function may be called in (FMI 2.0, section 4.2.4).
    pub fn allowed(self) -> StateMask {
        use Function as F;
        match self {
            F::SetDebugLogging => ALIVE,
            // Freeing is always possible, also after fmi2Fatal.
            F::FreeInstance => StateMask(ALIVE_IDLE.0 | S::FATAL.0),
            F::Reset => ALIVE_IDLE,
            F::SetupExperiment | F::EnterInitializationMode => StateMask::of(&[S::INSTANTIATED]),
            F::ExitInitializationMode => StateMask::of(&[S::INITIALIZATION_MODE]),
            F::Terminate => StateMask::of(&[S::STEP_COMPLETE, S::STEP_FAILED, S::STEP_CANCELED]),
            F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => GETTABLE,
            F::SetReal | F::SetInteger | F::SetBoolean | F::SetString => SETTABLE,
            F::GetFMUstate
            | F::SetFMUstate
            | F::FreeFMUstate
            | F::SerializedFMUstateSize
            | F::SerializeFMUstate
            | F::DeSerializeFMUstate => ALIVE_IDLE,
            F::GetDirectionalDerivative => GETTABLE,
            F::SetRealInputDerivatives => SETTABLE,
            F::GetRealOutputDerivatives => StateMask::of(&[
                S::STEP_COMPLETE,
                S::STEP_FAILED,
                S::STEP_CANCELED,
                S::TERMINATED,
                S::ERROR,
            ]),
            F::DoStep => StateMask::of(&[S::STEP_COMPLETE]),
            F::CancelStep => StateMask::of(&[S::STEP_IN_PROGRESS]),
            F::GetStatus
            | F::GetRealStatus
            | F::GetIntegerStatus
            | F::GetBooleanStatus
            | F::GetStringStatus => StateMask::of(&[
                S::STEP_COMPLETE,
                S::STEP_IN_PROGRESS,
                S::STEP_FAILED,
                S::STEP_CANCELED,
                S::TERMINATED,
            ]),
        }
    }
}

impl fmt::Display for Function {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fatal_only_allows_free() {
        use Function as F;
        let all = [
            F::SetDebugLogging,
            F::FreeInstance,
            F::SetupExperiment,
            F::EnterInitializationMode,
            F::ExitInitializationMode,
            F::Terminate,
            F::Reset,
            F::GetReal,
            F::SetReal,
            F::GetFMUstate,
            F::SetFMUstate,
            F::DoStep,
            F::CancelStep,
            F::GetStatus,
        ];
        for f in all {
            assert_eq!(S::FATAL.is_in(f.allowed()), f == F::FreeInstance, "{f}");
        }
    }

    #[test]
    fn error_state_allows_get_reset_free_and_fmu_state_only() {
        use Function as F;
        for f in [
            F::GetReal,
            F::GetString,
            F::Reset,
            F::FreeInstance,
            F::SetFMUstate,
        ] {
            assert!(S::ERROR.is_in(f.allowed()), "{f}");
        }
        for f in [
            F::SetReal,
            F::DoStep,
            F::Terminate,
            F::ExitInitializationMode,
        ] {
            assert!(!S::ERROR.is_in(f.allowed()), "{f}");
        }
    }

    #[test]
    fn normal_sequence_is_allowed() {
        use Function as F;
        assert!(S::INSTANTIATED.is_in(F::SetupExperiment.allowed()));
        assert!(S::INSTANTIATED.is_in(F::SetReal.allowed()));
        assert!(!S::INSTANTIATED.is_in(F::GetReal.allowed()));
        assert!(S::INITIALIZATION_MODE.is_in(F::GetReal.allowed()));
        assert!(S::STEP_COMPLETE.is_in(F::DoStep.allowed()));
        assert!(!S::STEP_FAILED.is_in(F::DoStep.allowed()));
        assert!(S::TERMINATED.is_in(F::GetReal.allowed()));
        assert!(!S::TERMINATED.is_in(F::SetReal.allowed()));
    }

    #[test]
    fn bits_round_trip_and_names() {
        for s in State::ALL {
            assert_eq!(State::from_bits(s.bits()), Some(s));
            assert_ne!(s.name(), "invalid");
        }
        assert_eq!(State::from_bits(3), None);
        assert_eq!(
            Function::Terminate.allowed().names(),
            "stepComplete, stepFailed, stepCanceled"
        );
    }
}
