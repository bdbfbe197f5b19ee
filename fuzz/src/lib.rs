//! What the AFL targets in `src/bin/` share: the parsers' cases (one source with the
//! property tests of `orchestrator/tests/fuzz_parsers.rs`), and driving the three
//! FMUs in process through `fmi2_slave::Instance`, so that AFL sees the coverage of the
//! state deserializer, the state machine and the models (the shipped binaries, loaded
//! through the C ABI, carry no instrumentation).

use fmi2_slave::sys::{fmi2Status, fmi2Type};
use fmi2_slave::{Causality, Instance, Logger, Model, VarType, Variables};

#[path = "../../orchestrator/tests/common/fuzz_cases.rs"]
pub mod parsers;

/// The workspace root.
pub fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fuzz/ has a parent")
        .to_owned()
}

/// Which FMU an input drives: its first byte, modulo 3.
pub fn with_model(data: &[u8], f: &mut dyn FnMut(&mut dyn Target, &[u8])) {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    match which % 3 {
        0 => f(&mut Fmu::<arm_model::ArmFmu>::new(), rest),
        1 => f(&mut Fmu::<controller_model::ControllerFmu>::new(), rest),
        _ => f(&mut Fmu::<patient_model::PatientFmu>::new(), rest),
    }
}

/// One FMU instance under fuzzing.
pub trait Target {
    /// Deserializes `bytes` (checksum fixed up, so the input reaches the decoder), sets
    /// the state and steps; every answer must be a defined status and every OK
    /// output finite.
    fn state_case(&mut self, bytes: &[u8]);
    /// Runs the call sequence that `ops` encodes (two bytes per call).
    fn calls_case(&mut self, ops: &[u8]);
    /// Valid serialized states (after initialization, and after some steps).
    fn valid_states(&mut self) -> Vec<Vec<u8>>;
}

/// An instance of FMU `M` with its Real inputs and outputs.
pub struct Fmu<M: Model> {
    inst: Instance<M>,
    inputs: Vec<u32>,
    outputs: Vec<u32>,
    time: f64,
}

const STEP: f64 = 1e-3;

impl<M: Model> Fmu<M> {
    /// A fresh instance (instantiated, nothing else).
    pub fn new() -> Self {
        let table = M::Variables::table();
        let real = |c: Causality| -> Vec<u32> {
            table
                .variables()
                .iter()
                .filter(|v| v.causality == c && v.var_type == VarType::Real)
                .map(|v| v.vr)
                .collect()
        };
        let (inputs, outputs) = (real(Causality::Input), real(Causality::Output));
        let inst = Instance::<M>::new(
            "fuzz",
            fmi2Type::CoSimulation,
            &fmi2_slave::guid::<M>(),
            Logger::silent("fuzz"),
        )
        .expect("the FMU instantiates");
        Fmu {
            inst,
            inputs,
            outputs,
            time: 0.0,
        }
    }

    fn initialize(&mut self) -> bool {
        self.inst.setup_experiment(None, 0.0, None) == fmi2Status::OK
            && self.inst.enter_initialization_mode() == fmi2Status::OK
            && self.inst.exit_initialization_mode() == fmi2Status::OK
    }

    /// Every OK read of the outputs is finite.
    fn check_outputs(&mut self) {
        let mut v = vec![0.0; self.outputs.len()];
        let vrs = self.outputs.clone();
        if self.inst.get_real(&vrs, &mut v) == fmi2Status::OK {
            for (vr, x) in vrs.iter().zip(&v) {
                assert!(
                    x.is_finite(),
                    "output vr {vr} = {x} after an OK fmi2GetReal"
                );
            }
        }
    }

    fn step(&mut self, h: f64) -> fmi2Status {
        let s = self.inst.do_step(self.time, h);
        if s == fmi2Status::OK {
            self.time += h;
        }
        s
    }
}

impl<M: Model> Default for Fmu<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: Model> Target for Fmu<M> {
    fn state_case(&mut self, bytes: &[u8]) {
        if !self.initialize() {
            return;
        }
        let mut b = bytes.to_vec();
        tests::state_bytes::fix_checksum(&mut b);
        let Ok(h) = self.inst.deserialize_fmu_state(&b, None) else {
            return;
        };
        if self.inst.set_fmu_state(h) != fmi2Status::OK {
            return;
        }
        self.time = self.inst.time();
        self.check_outputs();
        for _ in 0..3 {
            if self.step(STEP) != fmi2Status::OK {
                return;
            }
            self.check_outputs();
        }
    }

    fn calls_case(&mut self, ops: &[u8]) {
        let mut saved = Vec::new();
        for op in ops.chunks(2) {
            let (code, arg) = (op[0], op.get(1).copied().unwrap_or(0));
            let x = tests::hostile::REALS[usize::from(arg) % tests::hostile::REALS.len()];
            match code % 12 {
                0 => {
                    self.inst.setup_experiment(None, 0.0, None);
                }
                1 => {
                    self.inst.enter_initialization_mode();
                }
                2 => {
                    self.inst.exit_initialization_mode();
                }
                3 | 4 => {
                    // Steps of 1 ms, up to 2.55 s (and the refused: 0, negative).
                    let h = match arg {
                        0 => 0.0,
                        255 => -STEP,
                        k => f64::from(k) * STEP,
                    };
                    self.step(h);
                }
                5 | 6 => {
                    if let Some(&vr) = self
                        .inputs
                        .get(usize::from(arg / 12) % self.inputs.len().max(1))
                    {
                        self.inst.set_real(&[vr], &[x]);
                    }
                }
                7 => self.check_outputs(),
                8 => {
                    if let Ok(h) = self.inst.get_fmu_state(None) {
                        saved.push(h);
                    }
                }
                9 => {
                    if let Some(&h) = saved.get(usize::from(arg) % saved.len().max(1)) {
                        if self.inst.set_fmu_state(h) == fmi2Status::OK {
                            self.time = self.inst.time();
                        }
                    }
                }
                10 => {
                    self.inst.reset();
                    self.time = 0.0;
                }
                _ => {
                    self.inst.terminate();
                }
            }
        }
        self.check_outputs();
    }

    fn valid_states(&mut self) -> Vec<Vec<u8>> {
        let mut out = Vec::new();
        if !self.initialize() {
            return out;
        }
        for steps in [0, 20] {
            for _ in 0..steps {
                self.step(STEP);
            }
            if let Ok(h) = self.inst.get_fmu_state(None) {
                let f = fmi2_slave::state::Function::SerializeFMUstate;
                if let Ok(b) = self.inst.serialize_fmu_state(f, h) {
                    out.push(b);
                }
            }
        }
        out
    }
}
