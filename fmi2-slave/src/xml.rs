//! `modelDescription.xml` generated from the model's variable table and [`ModelInfo`],
//! written element by element (`fmi2_schema::writer`) in the order and with the
//! attributes of the FMI 2.0 schema (`fmi2ModelDescription.xsd`), one element per line.
//!
//! What the schema leaves to the writer, decided here:
//! - every Real variable with a unit refers to a `SimpleType` carrying the unit (its
//!   `declared_type`, or one generated per unit and named after the unit's quantity,
//!   e.g. `Torque`), and repeats the `unit` on the variable itself for tools that only
//!   look there (fmpy's `ModelVariable.unit`);
//! - `<ModelStructure>` lists that would be empty are left out (the schema requires at
//!   least one `<Unknown>` in each list present); an unknown that depends on nothing is
//!   written `dependencies=""`, one whose dependencies the model does not state is
//!   written without the attribute (meaning "depends on everything").
//!
//! The text is checked against an independent reader (the `fmi-schema` crate) and
//! fmpy's schema validation in the tests.
//!
//! [`ModelInfo`]: crate::ModelInfo

use std::collections::BTreeMap;

use crate::logging::LogCategory;
use crate::model::Model;
use crate::units;
use crate::variables::{Causality, Initial, Value, VarType, Variable, Variables};
use fmi2_schema::writer::Xml;

/// The name of the `SimpleType` carrying a variable's unit, if it has one.
fn type_name<V>(v: &Variable<V>) -> Option<String> {
    match (v.declared_type, v.unit) {
        (Some(t), _) => Some(t.to_string()),
        (None, Some(u)) => units::lookup(u).map(|d| d.quantity.to_string()),
        (None, None) => None,
    }
}

/// An attribute value that is always written.
fn some(v: impl ToString) -> Option<String> {
    Some(v.to_string())
}

/// `modelDescription.xml` of model `M` as text (UTF-8, indented, newline-terminated),
/// or every problem that prevents writing it.
pub fn model_description_xml<M: Model>() -> Result<String, Vec<String>> {
    let table = M::Variables::table();
    table.check()?;
    let table = &table;
    let info = M::info();
    let defaults = M::Variables::default();
    let vars = table.variables();
    let mut problems = Vec::new();

    // Units used, in a stable order, and simple types (name -> unit).
    let mut used_units: BTreeMap<&str, &units::UnitDef> = units::ALWAYS_DECLARED
        .iter()
        .filter_map(|u| units::lookup(u))
        .map(|d| (d.name, d))
        .collect();
    let mut simple_types: BTreeMap<String, (Option<&str>, Option<&str>)> = BTreeMap::new();
    for v in vars {
        if let Some(u) = v.unit {
            if let Some(d) = units::lookup(u) {
                used_units.insert(d.name, d);
            }
        }
        if let Some(t) = type_name(v) {
            let quantity = v
                .declared_type
                .or(v.unit.and_then(|u| units::lookup(u).map(|d| d.quantity)));
            match simple_types.get(&t) {
                Some((u, _)) if *u != v.unit => problems.push(format!(
                    "type {t:?} generated for units {u:?} and {:?}; give one of them a \
                     declared_type",
                    v.unit
                )),
                _ => {
                    simple_types.insert(t, (v.unit, quantity));
                }
            }
        }
        if vars.iter().any(|o| Some(&o.name) == type_name(v).as_ref()) {
            problems.push(format!(
                "type name {:?} of variable {} is also a variable name",
                type_name(v),
                v.name
            ));
        }
    }
    if !problems.is_empty() {
        return Err(problems);
    }

    let de = info.default_experiment;
    let mut x = Xml::document();
    x.open(
        "fmiModelDescription",
        &[
            ("fmiVersion", some("2.0")),
            ("modelName", some(info.model_name)),
            ("guid", some(crate::guid::guid_of::<M>(table))),
            ("description", some(info.description)),
            ("author", info.author.map(str::to_owned)),
            ("version", some(info.version)),
            (
                "generationTool",
                some(format!("fmi2-slave {}", env!("CARGO_PKG_VERSION"))),
            ),
            ("variableNamingConvention", some("structured")),
        ],
    );
    x.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", some(info.model_identifier)),
            ("needsExecutionTool", some(false)),
            ("canHandleVariableCommunicationStepSize", some(true)),
            ("canInterpolateInputs", some(false)),
            ("maxOutputDerivativeOrder", some(0)),
            // The standard's own spelling.
            ("canRunAsynchronuously", some(false)),
            ("canBeInstantiatedOnlyOncePerProcess", some(false)),
            ("canNotUseMemoryManagementFunctions", some(true)),
            ("canGetAndSetFMUstate", some(true)),
            ("canSerializeFMUstate", some(true)),
            ("providesDirectionalDerivative", some(false)),
        ],
    );
    if !used_units.is_empty() {
        x.open("UnitDefinitions", &[]);
        for d in used_units.values() {
            x.open("Unit", &[("name", some(d.name))]);
            let exponent = |e: i32| (e != 0).then(|| e.to_string());
            x.empty(
                "BaseUnit",
                &[
                    ("kg", exponent(d.kg)),
                    ("m", exponent(d.m)),
                    ("s", exponent(d.s)),
                    ("rad", exponent(d.rad)),
                ],
            );
            x.close("Unit");
        }
        x.close("UnitDefinitions");
    }
    if !simple_types.is_empty() {
        x.open("TypeDefinitions", &[]);
        for (name, (unit, quantity)) in &simple_types {
            x.open("SimpleType", &[("name", some(name))]);
            x.empty(
                "Real",
                &[
                    ("quantity", quantity.map(str::to_owned)),
                    ("unit", unit.map(str::to_owned)),
                ],
            );
            x.close("SimpleType");
        }
        x.close("TypeDefinitions");
    }
    x.open("LogCategories", &[]);
    for c in LogCategory::ALL {
        x.empty(
            "Category",
            &[
                ("name", some(c.name())),
                ("description", some(c.description())),
            ],
        );
    }
    x.close("LogCategories");
    x.empty(
        "DefaultExperiment",
        &[
            ("startTime", some(de.start_time)),
            ("stopTime", some(de.stop_time)),
            ("tolerance", de.tolerance.map(|t| t.to_string())),
            ("stepSize", some(de.step_size)),
        ],
    );

    x.open("ModelVariables", &[]);
    for v in vars {
        x.open(
            "ScalarVariable",
            &[
                ("name", some(&v.name)),
                ("valueReference", some(v.vr)),
                (
                    "description",
                    (!v.description.is_empty()).then(|| v.description.to_string()),
                ),
                ("causality", some(v.causality.name())),
                ("variability", some(v.variability.name())),
                ("initial", v.declared_initial.map(|i| i.name().to_owned())),
            ],
        );
        let start = v
            .has_start
            .then(|| v.get(&defaults))
            .map(|value| match value {
                Value::Real(x) => x.to_string(),
                Value::Integer(i) => i.to_string(),
                Value::Boolean(b) => b.to_string(),
                Value::String(s) => s,
            });
        match v.var_type {
            VarType::Real => {
                let declared_type = type_name(v);
                let unit = declared_type
                    .as_ref()
                    .and_then(|t| simple_types.get(t))
                    .and_then(|(u, _)| u.map(str::to_owned));
                x.empty(
                    "Real",
                    &[
                        ("declaredType", declared_type),
                        ("unit", unit),
                        ("start", start),
                    ],
                );
            }
            t => x.empty(t.name(), &[("start", start)]),
        }
        x.close("ScalarVariable");
    }
    x.close("ModelVariables");

    // XML indices are positions in ModelVariables, from 1. `None`: the model does not
    // say what the unknown depends on.
    let deps = |v: &Variable<M::Variables>, known: &dyn Fn(&Variable<M::Variables>) -> bool| {
        v.depends_on.map(|_| {
            vars.iter()
                .enumerate()
                .filter(|(_, o)| v.depends_on_variable(o) == Some(true) && known(o))
                .map(|(k, _)| (k + 1).to_string())
                .collect::<Vec<_>>()
                .join(" ")
        })
    };
    let is_input = |o: &Variable<M::Variables>| o.causality == Causality::Input;
    let is_initial_known = |o: &Variable<M::Variables>| {
        o.causality == Causality::Input || o.initial() == Some(Initial::Exact)
    };
    let outputs: Vec<(usize, Option<String>)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(k, v)| (k + 1, deps(v, &is_input)))
        .collect();
    let initial_unknowns: Vec<(usize, Option<String>)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(v.initial(), Some(Initial::Approx | Initial::Calculated)))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(k, v)| (k + 1, deps(v, &is_initial_known)))
        .collect();
    x.open("ModelStructure", &[]);
    // No <Derivatives>: a co-simulation FMU of this framework exposes no continuous
    // states. Lists without an unknown are left out, as the schema requires.
    for (list, unknowns) in [
        ("Outputs", &outputs),
        ("InitialUnknowns", &initial_unknowns),
    ] {
        if unknowns.is_empty() {
            continue;
        }
        x.open(list, &[]);
        for (index, dependencies) in unknowns {
            x.empty(
                "Unknown",
                &[
                    ("index", some(index)),
                    ("dependencies", dependencies.clone()),
                ],
            );
        }
        x.close(list);
    }
    x.close("ModelStructure");
    x.close("fmiModelDescription");
    Ok(x.finish())
}
