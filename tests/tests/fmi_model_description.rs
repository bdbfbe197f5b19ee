//! The two real FMUs' generated modelDescription.xml, parsed back with fmi-schema: the
//! ModelStructure is complete and consistent with the variables, the base units are
//! declared, and the GUID in the XML is the one the binary accepts.

use std::collections::BTreeSet;

use fmi2_slave::Model;
use fmi_schema::fmi2::{Causality, Fmi2ModelDescription, Initial, ScalarVariable, Variability};
use tests::binaries::Fmu;
use tests::slave::Slave;
use tests::target::Target;

fn parse<M: Model>() -> Fmi2ModelDescription {
    let xml = fmi2_slave::model_description_xml::<M>().expect("model description");
    fmi_schema::deserialize(&xml).expect("fmi-schema parses the generated XML")
}

/// `initial` in effect (the XML omits the default).
fn initial(v: &ScalarVariable) -> Option<Initial> {
    if let Some(i) = &v.initial {
        return Some(i.clone());
    }
    match (&v.causality, v.variability.unwrap_or_default()) {
        (Causality::Input | Causality::Independent, _) => None,
        (Causality::Parameter, _) => Some(Initial::Exact),
        (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
        (_, Variability::Constant) => Some(Initial::Exact),
        _ => Some(Initial::Calculated),
    }
}

fn check(fmu: Fmu, md: &Fmi2ModelDescription) {
    let name = fmu.name();
    let vars = &md.model_variables.variables;
    let idx = |k: u32| &vars[k as usize - 1];
    let ms = &md.model_structure;
    // Outputs: exactly the variables with causality output, each depending on inputs only.
    let outputs: BTreeSet<u32> = ms.outputs.unknowns.iter().map(|u| u.index).collect();
    let expected: BTreeSet<u32> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(k, _)| k as u32 + 1)
        .collect();
    assert_eq!(outputs, expected, "{name}: Outputs");
    for u in &ms.outputs.unknowns {
        for &d in &u.dependencies {
            assert_eq!(
                idx(d).causality,
                Causality::Input,
                "{name}: output {} depends on {}",
                idx(u.index).name,
                idx(d).name
            );
        }
    }
    // InitialUnknowns: outputs with initial approx/calculated and calculated parameters,
    // depending only on inputs and initial=exact variables.
    let init: BTreeSet<u32> = ms
        .initial_unknowns
        .unknowns
        .iter()
        .map(|u| u.index)
        .collect();
    let expected: BTreeSet<u32> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output && initial(v) != Some(Initial::Exact))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(k, _)| k as u32 + 1)
        .collect();
    assert_eq!(init, expected, "{name}: InitialUnknowns");
    for u in &ms.initial_unknowns.unknowns {
        for &d in &u.dependencies {
            let v = idx(d);
            assert!(
                v.causality == Causality::Input || initial(v) == Some(Initial::Exact),
                "{name}: initial unknown {} depends on {}",
                idx(u.index).name,
                v.name
            );
        }
    }
    assert!(ms.derivatives.unknowns.is_empty());
    // Value-reference order, structured names.
    assert!(vars
        .windows(2)
        .all(|w| w[0].value_reference < w[1].value_reference));
    assert_eq!(md.variable_naming_convention.as_deref(), Some("structured"));
    let units: BTreeSet<&str> = md
        .unit_definitions
        .as_ref()
        .unwrap()
        .units
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    for u in ["rad", "rad/s", "rad/s2", "N.m", "kg", "m", "kg.m2", "s"] {
        assert!(units.contains(u), "{name}: unit {u} not declared");
    }
    let de = md.default_experiment.as_ref().unwrap();
    assert_eq!(
        (de.start_time, de.stop_time, de.step_size),
        (Some(0.0), Some(20.0), Some(1e-3)),
        "{name}"
    );
    let cs = md.co_simulation.as_ref().unwrap();
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));
}

#[test]
fn model_structure_is_complete_and_consistent() {
    check(Fmu::Controller, &parse::<controller_model::ControllerFmu>());
    check(Fmu::Arm, &parse::<arm_model::ArmFmu>());
    check(Fmu::Patient, &parse::<patient_model::PatientFmu>());
}

#[test]
fn the_binary_accepts_the_guid_of_its_xml() {
    for (fmu, md) in [
        (Fmu::Controller, parse::<controller_model::ControllerFmu>()),
        (Fmu::Arm, parse::<arm_model::ArmFmu>()),
        (Fmu::Patient, parse::<patient_model::PatientFmu>()),
    ] {
        let t = Target::load(fmu);
        assert!(
            Slave::new(t.lib(), "guid", &md.guid).is_some(),
            "{}: the binary refuses the GUID of the generated XML: rebuild with `cargo fmu`",
            fmu.name()
        );
    }
}
