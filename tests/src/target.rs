//! What the generic C-ABI tests need to know about one FMU, taken from the model's own
//! variable table (the same table the binary was built from).

use fmi2_slave::{Causality, Model, VarType, Variability, Variables};

use std::sync::Arc;

use fmi2_host::{Api, Library};

use crate::binaries::{self, Fmu};

/// One FMU under test.
pub struct Target {
    /// Which FMU.
    pub fmu: Fmu,
    /// Its GUID, computed from the model crate.
    pub guid: String,
    /// Real inputs.
    pub inputs: Vec<u32>,
    /// Real outputs.
    pub outputs: Vec<u32>,
    /// A fixed Real parameter.
    pub fixed_parameter: u32,
    /// The name of every variable by value reference, for messages.
    pub names: Vec<(u32, String)>,
    /// A value reference no variable has.
    pub unknown_vr: u32,
    /// The loaded binary.
    pub library: Arc<Library>,
}

fn of<M: Model>(fmu: Fmu) -> Target {
    let table = M::Variables::table();
    let vars = table.variables();
    let real = |c: Causality| -> Vec<u32> {
        vars.iter()
            .filter(|v| v.causality == c && v.var_type == VarType::Real)
            .map(|v| v.vr)
            .collect()
    };
    let fixed_parameter = vars
        .iter()
        .find(|v| {
            v.causality == Causality::Parameter
                && v.variability == Variability::Fixed
                && v.var_type == VarType::Real
        })
        .map(|v| v.vr)
        .expect("the FMU has a fixed Real parameter");
    let path = binaries::library(fmu);
    let library =
        Library::load(&path).unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
    Target {
        fmu,
        guid: fmi2_slave::guid::<M>(),
        inputs: real(Causality::Input),
        outputs: real(Causality::Output),
        fixed_parameter,
        names: vars.iter().map(|v| (v.vr, v.name.clone())).collect(),
        unknown_vr: vars.iter().map(|v| v.vr).max().unwrap_or(0) + 1000,
        library,
    }
}

impl Target {
    /// The target for one FMU.
    pub fn load(fmu: Fmu) -> Target {
        match fmu {
            Fmu::Controller => of::<controller_model::ControllerFmu>(fmu),
            Fmu::Arm => of::<arm_model::ArmFmu>(fmu),
            Fmu::Patient => of::<patient_model::PatientFmu>(fmu),
        }
    }

    /// Every FMU.
    pub fn all() -> Vec<Target> {
        Fmu::ALL.into_iter().map(Target::load).collect()
    }

    /// The functions of the loaded binary, for raw calls.
    pub fn lib(&self) -> &Api {
        self.library.api()
    }

    /// The name of a value reference.
    pub fn name(&self, vr: u32) -> &str {
        self.names
            .iter()
            .find(|(v, _)| *v == vr)
            .map(|(_, n)| n.as_str())
            .unwrap_or("?")
    }
}
