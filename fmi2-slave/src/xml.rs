//! `modelDescription.xml` generated from the model's variable table and [`ModelInfo`],
//! written with the `fmi-schema` crate.
//!
//! Four things fmi-schema 0.8 cannot express, and what is done instead (all in
//! [`model_description_xml`]; the text still parses with fmi-schema):
//! - it always writes `<Derivatives>` (and the other ModelStructure lists), also when
//!   empty, which the schema forbids: empty lists are removed from the text;
//! - it writes the children of `fmiModelDescription` out of the schema's order
//!   (UnitDefinitions and TypeDefinitions after LogCategories and DefaultExperiment):
//!   those four elements are serialized separately and inserted in the standard's order;
//! - a `ScalarVariable`'s `<Real>` has no `unit` attribute there: every Real variable
//!   with a unit refers to a `SimpleType` (its `declared_type`, or one generated per unit
//!   and named after the unit's quantity, e.g. `Torque`) that carries the unit, which
//!   the standard makes equivalent; the `unit` attribute is also written on the variable
//!   itself, in the text, for tools that only look there;
//! - an `<Unknown>` with an empty `dependencies` list would be written without the
//!   attribute (meaning "depends on everything"); such unknowns are written with a
//!   sentinel index that is then replaced by `dependencies=""` in the text.
//!
//! [`ModelInfo`]: crate::ModelInfo

use std::collections::BTreeMap;

use fmi_schema::fmi2 as s;

use crate::logging::LogCategory;
use crate::model::Model;
use crate::units;
use crate::variables::{Causality, Initial, Value, VarType, Variable, Variables};

/// Sentinel written for "no dependencies", replaced in the text afterwards.
const NO_DEPENDENCIES: u32 = u32::MAX;

/// The name of the `SimpleType` carrying a variable's unit, if it has one.
fn type_name<V>(v: &Variable<V>) -> Option<String> {
    match (v.declared_type, v.unit) {
        (Some(t), _) => Some(t.to_string()),
        (None, Some(u)) => units::lookup(u).map(|d| d.quantity.to_string()),
        (None, None) => None,
    }
}

/// The model description of `M` as the `fmi-schema` structure.
pub fn model_description<M: Model>() -> Result<s::Fmi2ModelDescription, Vec<String>> {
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

    let model_variables = vars
        .iter()
        .map(|v| {
            let start = v.has_start.then(|| v.get(&defaults));
            let declared_type = type_name(v);
            let elem = match (v.var_type, start) {
                (VarType::Real, start) => s::ScalarVariableElement::Real(s::Real {
                    declared_type,
                    start: match start {
                        Some(Value::Real(x)) => Some(x),
                        _ => None,
                    },
                    ..Default::default()
                }),
                (VarType::Integer, start) => s::ScalarVariableElement::Integer(s::Integer {
                    declared_type: None,
                    start: match start {
                        Some(Value::Integer(x)) => Some(x),
                        _ => None,
                    },
                }),
                (VarType::Boolean, start) => s::ScalarVariableElement::Boolean(s::Boolean {
                    declared_type: None,
                    start: match start {
                        Some(Value::Boolean(x)) => Some(x),
                        _ => None,
                    },
                }),
                (VarType::String, _) => s::ScalarVariableElement::String,
            };
            s::ScalarVariable {
                name: v.name.clone(),
                value_reference: v.vr,
                description: (!v.description.is_empty()).then(|| v.description.to_string()),
                causality: causality(v.causality),
                variability: Some(variability(v.variability)),
                initial: v.declared_initial.map(initial),
                elem,
            }
        })
        .collect();

    // XML indices are positions in ModelVariables, from 1.
    let index = |k: usize| k as u32 + 1;
    let deps = |v: &Variable<M::Variables>, known: &dyn Fn(&Variable<M::Variables>) -> bool| {
        v.depends_on.map(|fields| {
            let mut d: Vec<u32> = vars
                .iter()
                .enumerate()
                .filter(|(_, o)| fields.contains(&o.field) && known(o))
                .map(|(k, _)| index(k))
                .collect();
            if d.is_empty() {
                d.push(NO_DEPENDENCIES);
            }
            d
        })
    };
    let unknown = |k: usize, dependencies: Option<Vec<u32>>| s::Fmi2VariableDependency {
        index: index(k),
        dependencies: dependencies.unwrap_or_default(),
        dependencies_kind: Vec::new(),
    };
    let is_input = |o: &Variable<M::Variables>| o.causality == Causality::Input;
    let is_initial_known = |o: &Variable<M::Variables>| {
        o.causality == Causality::Input || o.initial() == Some(Initial::Exact)
    };
    let outputs = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(k, v)| unknown(k, deps(v, &is_input)))
        .collect();
    let initial_unknowns = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(v.initial(), Some(Initial::Approx | Initial::Calculated)))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(k, v)| unknown(k, deps(v, &is_initial_known)))
        .collect();

    let de = info.default_experiment;
    Ok(s::Fmi2ModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.into(),
        guid: crate::guid::guid_of::<M>(table),
        description: Some(info.description.into()),
        author: info.author.map(Into::into),
        version: Some(info.version.into()),
        generation_tool: Some(format!("fmi2-slave {}", env!("CARGO_PKG_VERSION"))),
        variable_naming_convention: Some("structured".into()),
        co_simulation: Some(s::CoSimulation {
            model_identifier: info.model_identifier.into(),
            needs_execution_tool: Some(false),
            can_handle_variable_communication_step_size: Some(true),
            can_interpolate_inputs: Some(false),
            max_output_derivative_order: Some(0),
            can_run_asynchronuously: Some(false),
            can_be_instantiated_only_once_per_process: Some(false),
            can_not_use_memory_management_functions: Some(true),
            can_get_and_set_fmu_state: Some(true),
            can_serialize_fmu_state: Some(true),
            provides_directional_derivative: Some(false),
            source_files: None,
        }),
        log_categories: Some(s::LogCategories {
            categories: LogCategory::ALL
                .iter()
                .map(|c| s::Category {
                    name: c.name().into(),
                    description: Some(c.description().into()),
                })
                .collect(),
        }),
        default_experiment: Some(s::DefaultExperiment {
            start_time: Some(de.start_time),
            stop_time: Some(de.stop_time),
            tolerance: de.tolerance,
            step_size: Some(de.step_size),
        }),
        unit_definitions: (!used_units.is_empty()).then(|| s::UnitDefinitions {
            units: used_units
                .values()
                .map(|d| s::Fmi2Unit {
                    name: d.name.into(),
                    base_unit: Some(s::BaseUnit {
                        kg: (d.kg != 0).then_some(d.kg),
                        m: (d.m != 0).then_some(d.m),
                        s: (d.s != 0).then_some(d.s),
                        rad: (d.rad != 0).then_some(d.rad),
                        ..Default::default()
                    }),
                    display_unit: Vec::new(),
                })
                .collect(),
        }),
        type_definitions: (!simple_types.is_empty()).then(|| s::TypeDefinitions {
            types: simple_types
                .iter()
                .map(|(name, (unit, quantity))| s::SimpleType {
                    name: name.clone(),
                    description: None,
                    elem: s::SimpleTypeElement::Real(s::RealAttributes {
                        quantity: quantity.map(Into::into),
                        unit: unit.map(Into::into),
                        ..Default::default()
                    }),
                })
                .collect(),
        }),
        model_variables: s::ModelVariables {
            variables: model_variables,
        },
        model_structure: s::ModelStructure {
            outputs: s::Outputs { unknowns: outputs },
            derivatives: s::Derivatives::default(),
            initial_unknowns: s::InitialUnknowns {
                unknowns: initial_unknowns,
            },
        },
        ..Default::default()
    })
}

/// `modelDescription.xml` of model `M` as text (UTF-8, indented, newline-terminated),
/// or every problem that prevents writing it.
pub fn model_description_xml<M: Model>() -> Result<String, Vec<String>> {
    let mut md = model_description::<M>()?;
    // fmi-schema 0.8 writes UnitDefinitions and TypeDefinitions after LogCategories and
    // DefaultExperiment, but the FMI 2.0 schema wants UnitDefinitions, TypeDefinitions,
    // LogCategories, DefaultExperiment in that order (fmpy's validation rejects the
    // other). So those four are serialized on their own and put back, in the standard's
    // order, just before ModelVariables.
    let err = |e: fmi_schema::Error| vec![e.to_string()];
    let mut middle = String::new();
    if let Some(u) = md.unit_definitions.take() {
        middle += &fmi_schema::serialize(&u, true).map_err(err)?;
    }
    let md_types = md.type_definitions.take();
    if let Some(t) = &md_types {
        middle += &fmi_schema::serialize(t, true).map_err(err)?;
    }
    if let Some(l) = md.log_categories.take() {
        middle += &fmi_schema::serialize(&l, true).map_err(err)?;
    }
    if let Some(d) = md.default_experiment.take() {
        middle += &fmi_schema::serialize(&d, true).map_err(err)?;
    }
    let mut flat = fmi_schema::serialize(&md, false).map_err(err)?;
    // fmi-schema's <Real> of a ScalarVariable has no `unit` attribute: the unit comes
    // through the declared type, which is enough for the standard. Tools that only read a
    // variable's own attribute (fmpy's ModelVariable.unit) want it there as well, so it is
    // repeated on each variable (same value as its type's; `flat` holds no
    // TypeDefinitions at this point, so only variables match).
    if let Some(t) = &md_types {
        for st in &t.types {
            if let s::SimpleTypeElement::Real(r) = &st.elem {
                if let Some(unit) = &r.unit {
                    flat = flat.replace(
                        &format!("<Real declaredType=\"{}\"", st.name),
                        &format!("<Real declaredType=\"{}\" unit=\"{unit}\"", st.name),
                    );
                }
            }
        }
    }
    // Attribute values are escaped, so the first "<ModelVariables" is the element.
    let at = flat
        .find("<ModelVariables")
        .ok_or_else(|| vec!["fmi-schema wrote no ModelVariables".to_string()])?;
    flat.insert_str(at, &middle);
    // ModelStructure's lists are always written, but the schema requires at least one
    // Unknown in each list that is present: drop the empty ones (a co-simulation FMU
    // without continuous states has no Derivatives).
    for list in ["Outputs", "Derivatives", "InitialUnknowns"] {
        flat = flat
            .replace(&format!("<{list}/>"), "")
            .replace(&format!("<{list}></{list}>"), "");
    }
    let flat = flat.replace(
        &format!(" dependencies=\"{NO_DEPENDENCIES}\""),
        " dependencies=\"\"",
    );
    Ok(indent(&flat))
}

/// Puts one element per line, indented by depth (fmi-schema writes one long line; a
/// reviewable file in the repository wants lines). Only whitespace between tags changes.
fn indent(xml: &str) -> String {
    let mut out = String::with_capacity(xml.len() * 2);
    let mut depth: usize = 0;
    let mut rest = xml;
    while let Some(start) = rest.find('<') {
        let text = rest[..start].trim();
        if !text.is_empty() {
            out.push_str(text);
        }
        // The tag ends at the first '>' outside a quoted attribute value.
        let mut quote = None;
        let end = rest[start..].char_indices().find_map(|(k, ch)| {
            match (quote, ch) {
                (None, '"' | '\'') => quote = Some(ch),
                (Some(q), _) if ch == q => quote = None,
                (None, '>') => return Some(start + k + 1),
                _ => {}
            }
            None
        });
        let Some(end) = end else { break };
        let tag = &rest[start..end];
        let closing = tag.starts_with("</");
        let self_closing = tag.ends_with("/>") || tag.starts_with("<?");
        if closing {
            depth = depth.saturating_sub(1);
        }
        if !out.is_empty() {
            out.push('\n');
        }
        out.push_str(&"  ".repeat(depth));
        out.push_str(tag);
        if !closing && !self_closing {
            depth += 1;
        }
        rest = &rest[end..];
    }
    out.push('\n');
    out
}

fn causality(c: Causality) -> s::Causality {
    match c {
        Causality::Parameter => s::Causality::Parameter,
        Causality::CalculatedParameter => s::Causality::CalculatedParameter,
        Causality::Input => s::Causality::Input,
        Causality::Output => s::Causality::Output,
        Causality::Local => s::Causality::Local,
        Causality::Independent => s::Causality::Independent,
    }
}

fn variability(v: crate::Variability) -> s::Variability {
    use crate::Variability as V;
    match v {
        V::Constant => s::Variability::Constant,
        V::Fixed => s::Variability::Fixed,
        V::Tunable => s::Variability::Tunable,
        V::Discrete => s::Variability::Discrete,
        V::Continuous => s::Variability::Continuous,
    }
}

fn initial(i: Initial) -> s::Initial {
    match i {
        Initial::Exact => s::Initial::Exact,
        Initial::Approx => s::Initial::Approx,
        Initial::Calculated => s::Initial::Calculated,
    }
}
