//! modelDescription.xml of the example model: generated, parsed back with fmi-schema,
//! checked attribute by attribute.
mod common;

use fmi2_slave::example::{Oscillator, OscillatorVars};
use fmi2_slave::{model_description_xml, Variables};
use fmi_schema::fmi2::{Causality, Fmi2ModelDescription, ScalarVariableElement, SimpleTypeElement};

fn parsed() -> (String, Fmi2ModelDescription) {
    let xml = model_description_xml::<Oscillator>().expect("xml");
    let md: Fmi2ModelDescription = fmi_schema::deserialize(&xml).expect("fmi-schema parses it");
    (xml, md)
}

#[test]
fn header_and_capabilities() {
    let (xml, md) = parsed();
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription"));
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "Oscillator");
    assert_eq!(md.guid, fmi2_slave::guid::<Oscillator>());
    assert_eq!(md.variable_naming_convention.as_deref(), Some("structured"));
    assert!(md
        .generation_tool
        .as_deref()
        .unwrap()
        .starts_with("fmi2-slave"));
    let cs = md.co_simulation.as_ref().expect("CoSimulation");
    assert_eq!(cs.model_identifier, "oscillator_fmu");
    assert_eq!(cs.can_handle_variable_communication_step_size, Some(true));
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    assert_eq!(cs.can_not_use_memory_management_functions, Some(true));
    assert_eq!(cs.can_run_asynchronuously, Some(false));
    assert_eq!(cs.provides_directional_derivative, Some(false));
    assert!(md.model_exchange.is_none());
    let de = md.default_experiment.as_ref().unwrap();
    assert_eq!(
        (de.start_time, de.stop_time, de.step_size),
        (Some(0.0), Some(10.0), Some(1e-2))
    );
    let cats: Vec<&str> = md
        .log_categories
        .as_ref()
        .unwrap()
        .categories
        .iter()
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(
        cats,
        [
            "logEvents",
            "logSingularLinearSystems",
            "logNonlinearSystems",
            "logDynamicStateSelection",
            "logStatusWarning",
            "logStatusDiscard",
            "logStatusError",
            "logStatusFatal",
            "logStatusPending",
            "logAll"
        ]
    );
}

#[test]
fn variables_in_value_reference_order_with_structured_names() {
    let (_, md) = parsed();
    let vars = &md.model_variables.variables;
    let table = OscillatorVars::table();
    assert_eq!(vars.len(), table.variables().len());
    let vrs: Vec<u32> = vars.iter().map(|v| v.value_reference).collect();
    let mut sorted = vrs.clone();
    sorted.sort_unstable();
    assert_eq!(vrs, sorted);
    let names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(&names[3..5], ["K[1]", "K[2]"]);
    let k = md.model_variable_by_name("k").unwrap();
    assert_eq!(k.causality, Causality::Parameter);
    match &k.elem {
        ScalarVariableElement::Real(r) => {
            assert_eq!(r.start, Some(4.0));
            assert_eq!(
                r.declared_type.as_deref(),
                Some("TranslationalSpringConstant")
            );
        }
        e => panic!("k is {e:?}"),
    }
    // Outputs and calculated parameters have no start value.
    for name in ["body.x", "body.v", "omega", "steps"] {
        let v = md.model_variable_by_name(name).unwrap();
        let has_start = match &v.elem {
            ScalarVariableElement::Real(r) => r.start.is_some(),
            ScalarVariableElement::Integer(i) => i.start.is_some(),
            _ => false,
        };
        assert!(!has_start, "{name}");
    }
    match &md.model_variable_by_name("damped").unwrap().elem {
        ScalarVariableElement::Boolean(b) => assert_eq!(b.start, Some(true)),
        e => panic!("damped is {e:?}"),
    }
}

#[test]
fn units_and_types_carry_the_units() {
    let (_, md) = parsed();
    let units: Vec<&str> = md
        .unit_definitions
        .as_ref()
        .unwrap()
        .units
        .iter()
        .map(|u| u.name.as_str())
        .collect();
    // The units used, plus the project's base set declared in every FMU.
    let used = ["kg", "m", "m/s", "m/s2", "N", "N/m", "N.s/m", "rad/s"];
    let base = ["rad", "rad/s", "rad/s2", "N.m", "kg", "m", "kg.m2", "s"];
    for u in used.iter().chain(&base) {
        assert!(units.contains(u), "{u} missing from {units:?}");
    }
    assert_eq!(units.len(), 13, "nothing else: {units:?}");
    let types = &md.type_definitions.as_ref().unwrap().types;
    let position = types.iter().find(|t| t.name == "Position").unwrap();
    match &position.elem {
        SimpleTypeElement::Real(r) => assert_eq!(r.unit.as_deref(), Some("m")),
        e => panic!("{e:?}"),
    }
    // Every unit named by a type is defined.
    for t in types {
        if let SimpleTypeElement::Real(r) = &t.elem {
            assert!(units.contains(&r.unit.as_deref().unwrap()), "{}", t.name);
        }
    }
}

#[test]
fn model_structure_outputs_and_initial_unknowns() {
    let (xml, md) = parsed();
    let index = |name: &str| {
        md.model_variables
            .variables
            .iter()
            .position(|v| v.name == name)
            .unwrap() as u32
            + 1
    };
    let outs = &md.model_structure.outputs.unknowns;
    let out_idx: Vec<u32> = outs.iter().map(|u| u.index).collect();
    assert_eq!(
        out_idx,
        [
            index("body.x"),
            index("body.v"),
            index("body.a"),
            index("steps")
        ]
    );
    // body.a depends directly on the input force only (parameters are not listed in
    // Outputs); body.x has no input dependency: written as dependencies="".
    let a = outs.iter().find(|u| u.index == index("body.a")).unwrap();
    assert_eq!(a.dependencies, [index("force")]);
    assert!(xml.contains(&format!(
        "<Unknown index=\"{}\" dependencies=\"\"/>",
        index("body.x")
    )));
    let init = &md.model_structure.initial_unknowns.unknowns;
    let init_idx: Vec<u32> = init.iter().map(|u| u.index).collect();
    assert_eq!(
        init_idx,
        [
            index("body.x"),
            index("body.v"),
            index("body.a"),
            index("omega"),
            index("steps")
        ]
    );
    let x = init.iter().find(|u| u.index == index("body.x")).unwrap();
    assert_eq!(x.dependencies, [index("x0")]);
    let omega = init.iter().find(|u| u.index == index("omega")).unwrap();
    assert_eq!(omega.dependencies, [index("m"), index("k")]);
}

#[test]
fn generation_is_deterministic() {
    assert_eq!(
        model_description_xml::<Oscillator>().unwrap(),
        model_description_xml::<Oscillator>().unwrap()
    );
}

#[test]
fn top_level_elements_follow_the_fmi2_schema_order() {
    let (xml, _) = parsed();
    let order = [
        "<CoSimulation",
        "<UnitDefinitions>",
        "<TypeDefinitions>",
        "<LogCategories>",
        "<DefaultExperiment",
        "<ModelVariables>",
        "<ModelStructure>",
    ];
    let pos: Vec<usize> = order
        .iter()
        .map(|tag| xml.find(tag).unwrap_or_else(|| panic!("{tag} missing")))
        .collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "{order:?} at {pos:?}");
}

#[test]
fn no_empty_model_structure_lists() {
    let (xml, md) = parsed();
    assert!(md.model_structure.derivatives.unknowns.is_empty());
    assert!(
        !xml.contains("<Derivatives"),
        "empty Derivatives must not be written"
    );
}

#[test]
fn variables_carry_their_unit_as_well_as_their_type() {
    let (xml, _) = parsed();
    assert!(
        xml.contains(
            "<Real declaredType=\"TranslationalSpringConstant\" unit=\"N/m\" start=\"4\"/>"
        ),
        "{xml}"
    );
    assert!(xml.contains("<Real declaredType=\"Position\" unit=\"m\"/>"));
    // Types themselves are untouched.
    assert!(xml.contains("<Real quantity=\"Position\" unit=\"m\"/>"));
}

#[test]
fn string_start_values_are_written_and_every_attribute_is_escaped() {
    let xml = model_description_xml::<common::Faulty>().expect("xml");
    assert!(
        xml.contains(r#"<String start="a&lt;b &amp; &apos;c&apos; &quot;d&quot;"/>"#),
        "{xml}"
    );
    let md: Fmi2ModelDescription = fmi_schema::deserialize(&xml).expect("fmi-schema parses it");
    let label = md
        .model_variables
        .variables
        .iter()
        .find(|v| v.name == "label")
        .expect("label");
    assert!(matches!(label.elem, ScalarVariableElement::String));
}
