//! `modelDescription.xml` of an FMI 2.0 FMU: what the master needs to know about it.
//!
//! The file is parsed with `roxmltree` into plain Rust structs. We evaluated the
//! `fmi-schema` crate first (0.2.1 and 0.8.0): 0.8 rejects valid FMI 2.0 files outright
//! (its `ScalarVariable` is `strict(unknown_attribute)` and does not know the standard
//! attribute `canHandleMultipleSetPerTimeInstant`, which OpenModelica writes), and neither
//! version reads the `unit` of a `<Real>`, which the master must check on every
//! connection. A lenient reader of the few elements a co-simulation master needs is
//! shorter than working around both.
//!
//! Only what the master uses is kept: the header attributes, the `<CoSimulation>`
//! capabilities, `<DefaultExperiment>`, type definitions (for units declared through a
//! `declaredType`), the variables and the `<ModelStructure>` output dependencies.
//!
//! Besides malformed XML and values, two things FMI 2.0 forbids are refused, naming the
//! variables: two inputs on one value reference of one type (aliases are allowed,
//! but two inputs cannot both be set), and a variable other than an output listed under
//! `<ModelStructure><Outputs>`.

use std::collections::HashMap;
use std::fmt;

use crate::error::{quoted, Error};
pub use crate::vocabulary::{Causality, Initial, VarType, Variability};

/// A start value as written in the XML.
#[derive(Clone, Debug, PartialEq)]
pub enum StartValue {
    /// Real or (for display) any numeric start.
    Real(f64),
    /// Integer or Enumeration.
    Integer(i32),
    /// Boolean.
    Boolean(bool),
    /// String.
    String(String),
}

impl fmt::Display for StartValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Real(x) => write!(f, "{x}"),
            Self::Integer(i) => write!(f, "{i}"),
            Self::Boolean(b) => write!(f, "{b}"),
            Self::String(s) => write!(f, "{s:?}"),
        }
    }
}

/// One `<ScalarVariable>`.
#[derive(Clone, Debug)]
pub struct Variable {
    /// Its name, unique in the FMU.
    pub name: String,
    /// Value reference used in every get/set call.
    pub value_reference: u32,
    /// Base type.
    pub var_type: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial` attribute if given (see [`Variable::effective_initial`] for the
    /// standard's default when it is not).
    pub initial: Option<Initial>,
    /// Unit: the element's own `unit`, else the unit of its `declaredType`.
    pub unit: Option<String>,
    /// `declaredType` if any.
    pub declared_type: Option<String>,
    /// Start value if given.
    pub start: Option<StartValue>,
    /// Description text.
    pub description: Option<String>,
    /// Smallest allowed value (`min` of a Real, Integer or Enumeration, else of its
    /// `declaredType`).
    pub min: Option<f64>,
    /// Largest allowed value (`max`, likewise).
    pub max: Option<f64>,
    /// An Enumeration's items (name, value) from its `declaredType`.
    pub items: Vec<(String, i32)>,
}

impl Variable {
    /// Its `initial`: the attribute, else the standard's default for its causality and
    /// variability (FMI 2.0, 2.2.7); `None` for inputs and the independent variable.
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial
            .or_else(|| Initial::default_for(self.causality, self.variability))
    }

    /// Why `value` is not allowed for this variable (outside `min`..`max`, or not an
    /// item of its enumeration), if it is not; `None` if it is.
    pub fn out_of_range(&self, value: f64) -> Option<String> {
        if let Some(min) = self.min.filter(|&m| value < m) {
            return Some(format!("{value} is below its min = {min}"));
        }
        if let Some(max) = self.max.filter(|&m| value > m) {
            return Some(format!("{value} is above its max = {max}"));
        }
        if self.var_type == VarType::Enumeration
            && !self.items.is_empty()
            && !self.items.iter().any(|(_, v)| f64::from(*v) == value)
        {
            let items: Vec<String> = self
                .items
                .iter()
                .map(|(n, v)| format!("{v} ({n})"))
                .collect();
            return Some(format!(
                "{value} is not an item of its enumeration {}: {}",
                self.declared_type.as_deref().unwrap_or("?"),
                items.join(", ")
            ));
        }
        None
    }
}

/// An output (by variable index) and the variables it depends on, `None` when the
/// `dependencies` attribute is absent (the standard's "depends on all inputs and
/// states").
pub type OutputDependencies = (usize, Option<Vec<usize>>);

/// What a `<SimpleType>` gives the variables declared with it.
#[derive(Clone, Debug, Default)]
struct SimpleType {
    unit: Option<String>,
    min: Option<f64>,
    max: Option<f64>,
    items: Vec<(String, i32)>,
}

/// `<CoSimulation>` capabilities.
#[derive(Clone, Debug, Default)]
pub struct CoSimulation {
    /// Name of the shared library (without extension) and prefix of nothing (FMI 2.0 has no prefixes).
    pub model_identifier: String,
    /// `needsExecutionTool`.
    pub needs_execution_tool: bool,
    /// `canHandleVariableCommunicationStepSize`.
    pub can_handle_variable_step: bool,
    /// `canInterpolateInputs`.
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`.
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (sic, as in the standard).
    pub can_run_asynchronously: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub only_once_per_process: bool,
    /// `canNotUseMemoryManagementFunctions`.
    pub cannot_use_memory_functions: bool,
    /// `canGetAndSetFMUstate`.
    pub can_get_set_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_state: bool,
    /// `providesDirectionalDerivative`.
    pub provides_directional_derivative: bool,
}

/// `<DefaultExperiment>`.
#[derive(Clone, Debug, Default)]
pub struct DefaultExperiment {
    /// `startTime`.
    pub start_time: Option<f64>,
    /// `stopTime`.
    pub stop_time: Option<f64>,
    /// `tolerance`.
    pub tolerance: Option<f64>,
    /// `stepSize`.
    pub step_size: Option<f64>,
}

/// One `<UnitDefinitions><Unit>`: a unit's name and, if given, its `<BaseUnit>`.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitDefinition {
    /// `name`, as variables' `unit` attributes refer to it.
    pub name: String,
    /// `<BaseUnit>`, if present.
    pub base_unit: Option<BaseUnit>,
}

/// `<BaseUnit>`: the unit as `factor * (SI base units with these exponents) + offset`
/// (FMI 2.0 section 2.2.2; SSP 1.0 uses the same eight exponents, factor and offset).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseUnit {
    /// Exponents of kg, m, s, A, K, mol, cd, rad, in that order.
    pub exponents: [i32; 8],
    /// `factor` (default 1).
    pub factor: f64,
    /// `offset` (default 0).
    pub offset: f64,
}

impl BaseUnit {
    /// Attribute names of the exponents, in the order of [`Self::exponents`].
    pub const EXPONENT_NAMES: [&'static str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];
}

/// The parsed `modelDescription.xml`.
#[derive(Clone, Debug)]
pub struct ModelDescription {
    /// `fmiVersion`.
    pub fmi_version: String,
    /// `modelName`.
    pub model_name: String,
    /// `guid`: passed to `fmi2Instantiate`, which checks it.
    pub guid: String,
    /// `description`.
    pub description: Option<String>,
    /// `generationTool`.
    pub generation_tool: Option<String>,
    /// Present if the FMU supports co-simulation.
    pub co_simulation: Option<CoSimulation>,
    /// True if the FMU also declares Model Exchange (informational only).
    pub model_exchange: bool,
    /// `<DefaultExperiment>` if present.
    pub default_experiment: Option<DefaultExperiment>,
    /// `<UnitDefinitions>`, in file order.
    pub unit_definitions: Vec<UnitDefinition>,
    /// Variables in file order (index `i` is XML index `i + 1`).
    pub variables: Vec<Variable>,
    /// Output dependencies from `<ModelStructure><Outputs>`: for each output (by variable
    /// index into [`Self::variables`]), the indices it depends on, or `None` when the
    /// attribute is absent (the standard's "depends on all inputs and states").
    pub output_dependencies: Vec<OutputDependencies>,
    by_name: HashMap<String, usize>,
}

impl ModelDescription {
    /// Parses the text of a `modelDescription.xml`; `origin` names the file in errors.
    /// Each element is read by its own function below, in file order.
    pub fn parse(xml: &str, origin: &str) -> Result<Self, Error> {
        let r = Reader { origin };
        crate::xml_depth::check_depth(xml).map_err(|m| r.err(m))?;
        let doc = roxmltree::Document::parse(xml).map_err(|e| r.err(e.to_string()))?;
        let root = doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(r.err(format!(
                "root element is <{}>, expected <fmiModelDescription>",
                root.tag_name().name()
            )));
        }
        let child = |name: &str| root.children().find(|c| c.has_tag_name(name));
        let fmi_version = r.req(root, "fmiVersion")?;
        let model_name = r.req(root, "modelName")?;
        // FMI 3.0 names it instantiationToken; a missing guid is reported by the version check.
        let guid = attr(root, "guid").unwrap_or_default();
        let co_simulation = child("CoSimulation")
            .map(|cs| r.co_simulation(cs))
            .transpose()?;
        let default_experiment = child("DefaultExperiment")
            .map(|de| r.default_experiment(de))
            .transpose()?;
        let unit_definitions = match child("UnitDefinitions") {
            Some(ud) => r.unit_definitions(ud)?,
            None => Vec::new(),
        };
        let types = match child("TypeDefinitions") {
            Some(td) => r.type_definitions(td)?,
            None => HashMap::new(),
        };
        let variables = match child("ModelVariables") {
            Some(mv) => mv
                .children()
                .filter(|c| c.has_tag_name("ScalarVariable"))
                .map(|sv| r.variable(sv, &types))
                .collect::<Result<Vec<_>, _>>()?,
            None => Vec::new(),
        };
        r.check_input_aliases(&variables)?;
        let output_dependencies = match child("ModelStructure")
            .and_then(|ms| ms.children().find(|c| c.has_tag_name("Outputs")))
        {
            Some(outputs) => r.output_dependencies(outputs, &variables)?,
            None => Vec::new(),
        };
        let by_name = variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        Ok(Self {
            fmi_version,
            model_name,
            guid,
            description: attr(root, "description"),
            generation_tool: attr(root, "generationTool"),
            co_simulation,
            model_exchange: child("ModelExchange").is_some(),
            default_experiment,
            unit_definitions,
            variables,
            output_dependencies,
            by_name,
        })
    }

    /// Index of the variable called `name`, if any.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// The variable called `name`, if any.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.index_of(name).map(|i| &self.variables[i])
    }

    /// Up to three variable names closest to `name` (for "did you mean" messages).
    pub fn closest_names(&self, name: &str) -> Vec<String> {
        closest(name, self.variables.iter().map(|v| v.name.as_str()))
    }

    /// True if output `output` (a variable index) may depend on `input` (a variable index)
    /// at the same instant, according to `<ModelStructure>`. An output not listed, or
    /// listed without a `dependencies` attribute, is taken to depend on every input.
    pub fn output_depends_on(&self, output: usize, input: usize) -> bool {
        match self.output_dependencies.iter().find(|(o, _)| *o == output) {
            Some((_, Some(deps))) => deps.contains(&input),
            _ => true,
        }
    }
}

/// An attribute's value, if present.
fn attr(n: roxmltree::Node, a: &str) -> Option<String> {
    n.attribute(a).map(str::to_owned)
}

/// Reads the elements of one file, naming it in every error.
struct Reader<'a> {
    origin: &'a str,
}

impl Reader<'_> {
    fn err(&self, message: String) -> Error {
        Error {
            path: self.origin.to_owned(),
            message,
        }
    }

    /// A required attribute.
    fn req(&self, n: roxmltree::Node, a: &str) -> Result<String, Error> {
        n.attribute(a)
            .map(str::to_owned)
            .ok_or_else(|| self.err(format!("<{}> has no attribute {a:?}", n.tag_name().name())))
    }

    /// An optional number.
    fn num(&self, n: roxmltree::Node, a: &str) -> Result<Option<f64>, Error> {
        n.attribute(a)
            .map(|v| {
                v.trim().parse::<f64>().map_err(|_| {
                    self.err(format!(
                        "<{} {a}={}> is not a number",
                        n.tag_name().name(),
                        quoted(v)
                    ))
                })
            })
            .transpose()
    }

    /// `<CoSimulation>`: the model identifier and the capability flags.
    fn co_simulation(&self, cs: roxmltree::Node) -> Result<CoSimulation, Error> {
        let flag = |a: &str| -> Result<bool, Error> {
            match cs.attribute(a) {
                None => Ok(false),
                Some("true") | Some("1") => Ok(true),
                Some("false") | Some("0") => Ok(false),
                Some(v) => {
                    Err(self.err(format!("<CoSimulation {a}={}> is not a boolean", quoted(v))))
                }
            }
        };
        Ok(CoSimulation {
            model_identifier: self.req(cs, "modelIdentifier")?,
            needs_execution_tool: flag("needsExecutionTool")?,
            can_handle_variable_step: flag("canHandleVariableCommunicationStepSize")?,
            can_interpolate_inputs: flag("canInterpolateInputs")?,
            max_output_derivative_order: cs
                .attribute("maxOutputDerivativeOrder")
                .and_then(|v| v.parse().ok())
                .unwrap_or(0),
            can_run_asynchronously: flag("canRunAsynchronuously")?,
            only_once_per_process: flag("canBeInstantiatedOnlyOncePerProcess")?,
            cannot_use_memory_functions: flag("canNotUseMemoryManagementFunctions")?,
            can_get_set_state: flag("canGetAndSetFMUstate")?,
            can_serialize_state: flag("canSerializeFMUstate")?,
            provides_directional_derivative: flag("providesDirectionalDerivative")?,
        })
    }

    /// `<DefaultExperiment>`.
    fn default_experiment(&self, de: roxmltree::Node) -> Result<DefaultExperiment, Error> {
        Ok(DefaultExperiment {
            start_time: self.num(de, "startTime")?,
            stop_time: self.num(de, "stopTime")?,
            tolerance: self.num(de, "tolerance")?,
            step_size: self.num(de, "stepSize")?,
        })
    }

    /// `<UnitDefinitions>`: each `<Unit>` with its `<BaseUnit>`, if any.
    fn unit_definitions(&self, ud: roxmltree::Node) -> Result<Vec<UnitDefinition>, Error> {
        let mut units = Vec::new();
        for u in ud.children().filter(|c| c.has_tag_name("Unit")) {
            let base_unit = match u.children().find(|c| c.has_tag_name("BaseUnit")) {
                None => None,
                Some(b) => {
                    let mut exponents = [0; 8];
                    for (e, a) in exponents.iter_mut().zip(BaseUnit::EXPONENT_NAMES) {
                        if let Some(v) = b.attribute(a) {
                            *e = v.trim().parse().map_err(|_| {
                                self.err(format!("<BaseUnit {a}={}> is not an integer", quoted(v)))
                            })?;
                        }
                    }
                    Some(BaseUnit {
                        exponents,
                        factor: self.num(b, "factor")?.unwrap_or(1.0),
                        offset: self.num(b, "offset")?.unwrap_or(0.0),
                    })
                }
            };
            units.push(UnitDefinition {
                name: self.req(u, "name")?,
                base_unit,
            });
        }
        Ok(units)
    }

    /// `<TypeDefinitions>`: `<SimpleType name=..><Real unit=.. min=.. max=../>` or
    /// `<Enumeration><Item name=.. value=../>...</Enumeration>`, by name.
    fn type_definitions(&self, td: roxmltree::Node) -> Result<HashMap<String, SimpleType>, Error> {
        let mut types = HashMap::new();
        for st in td.children().filter(|c| c.has_tag_name("SimpleType")) {
            let (Some(name), Some(elem)) =
                (st.attribute("name"), st.children().find(|c| c.is_element()))
            else {
                continue;
            };
            let mut items = Vec::new();
            if elem.has_tag_name("Enumeration") {
                for item in elem.children().filter(|c| c.has_tag_name("Item")) {
                    let n = self.req(item, "name")?;
                    let v = self.req(item, "value")?;
                    let v = v.trim().parse::<i32>().map_err(|_| {
                        self.err(format!(
                            "type {name:?}: item {n:?} has value {}, not an integer",
                            quoted(&v)
                        ))
                    })?;
                    items.push((n, v));
                }
            }
            types.insert(
                name.to_owned(),
                SimpleType {
                    unit: attr(elem, "unit"),
                    min: self.num(elem, "min")?,
                    max: self.num(elem, "max")?,
                    items,
                },
            );
        }
        Ok(types)
    }

    /// One `<ScalarVariable>`, with what its declared type gives it (unit, bounds,
    /// enumeration items) where it does not say.
    fn variable(
        &self,
        sv: roxmltree::Node,
        types: &HashMap<String, SimpleType>,
    ) -> Result<Variable, Error> {
        let name = self.req(sv, "name")?;
        let vr_text = self.req(sv, "valueReference")?;
        let value_reference = vr_text.trim().parse::<u32>().map_err(|_| {
            self.err(format!(
                "variable {name:?}: valueReference {vr_text:?} is not an unsigned integer"
            ))
        })?;
        let causality = match sv.attribute("causality") {
            None => Causality::Local,
            Some(c) => Causality::parse(c)
                .ok_or_else(|| self.err(format!("variable {name:?}: unknown causality {c:?}")))?,
        };
        let variability = match sv.attribute("variability") {
            None => Variability::Continuous,
            Some(v) => Variability::parse(v).ok_or_else(|| {
                self.err(format!(
                    "variable {name:?}: unknown variability {}",
                    quoted(v)
                ))
            })?,
        };
        let initial = match sv.attribute("initial") {
            None => None,
            Some(i) => Some(Initial::parse(i).ok_or_else(|| {
                self.err(format!("variable {name:?}: unknown initial {}", quoted(i)))
            })?),
        };
        let elem = sv
            .children()
            .find(|c| c.is_element())
            .ok_or_else(|| self.err(format!("variable {name:?} has no type element")))?;
        let var_type = match elem.tag_name().name() {
            "Real" => VarType::Real,
            "Integer" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Enumeration" => VarType::Enumeration,
            other => {
                return Err(self.err(format!("variable {name:?}: unknown type element <{other}>")))
            }
        };
        let start = match elem.attribute("start") {
            None => None,
            Some(s) => Some(start_value(var_type, s).ok_or_else(|| {
                self.err(format!(
                    "variable {name:?}: start {} is not a valid {var_type}",
                    quoted(s)
                ))
            })?),
        };
        let declared_type = attr(elem, "declaredType");
        let declared = declared_type.as_ref().and_then(|t| types.get(t));
        let unit = attr(elem, "unit").or_else(|| declared.and_then(|t| t.unit.clone()));
        let bounded = matches!(
            var_type,
            VarType::Real | VarType::Integer | VarType::Enumeration
        );
        let (min, max) = if bounded {
            (
                self.num(elem, "min")?.or(declared.and_then(|t| t.min)),
                self.num(elem, "max")?.or(declared.and_then(|t| t.max)),
            )
        } else {
            (None, None)
        };
        let items = match (var_type, declared) {
            (VarType::Enumeration, Some(t)) => t.items.clone(),
            _ => Vec::new(),
        };
        Ok(Variable {
            name,
            value_reference,
            var_type,
            causality,
            variability,
            initial,
            unit,
            declared_type,
            start,
            description: attr(sv, "description"),
            min,
            max,
            items,
        })
    }

    /// Variables of one exchange type with one value reference are aliases (FMI 2.0,
    /// 2.2.7): allowed, except that two inputs may not share one, since each input is
    /// set on its own and the master would drive one variable twice.
    fn check_input_aliases(&self, variables: &[Variable]) -> Result<(), Error> {
        let mut inputs: HashMap<(VarType, u32), usize> = HashMap::new();
        for (i, v) in variables.iter().enumerate() {
            if v.causality != Causality::Input {
                continue;
            }
            let key = (v.var_type.exchange_type(), v.value_reference);
            if let Some(j) = inputs.insert(key, i) {
                return Err(self.err(format!(
                    "inputs {:?} and {:?} share the valueReference {} of type {}; two inputs \
                     may not be aliases (FMI 2.0, 2.2.7), so one of them cannot be set",
                    variables[j].name, v.name, v.value_reference, key.0
                )));
            }
        }
        Ok(())
    }

    /// `<ModelStructure><Outputs>`: each output's dependencies (variable indices), or
    /// `None` without the attribute; it must list outputs only.
    fn output_dependencies(
        &self,
        outputs: roxmltree::Node,
        variables: &[Variable],
    ) -> Result<Vec<OutputDependencies>, Error> {
        let index = |text: &str| -> Result<usize, Error> {
            let i: usize = text.parse().map_err(|_| {
                self.err(format!(
                    "ModelStructure index {} is not a number",
                    quoted(text)
                ))
            })?;
            if i == 0 || i > variables.len() {
                return Err(self.err(format!(
                    "ModelStructure index {i} is outside 1..={}",
                    variables.len()
                )));
            }
            Ok(i - 1)
        };
        let mut deps_of = Vec::new();
        for u in outputs.children().filter(|c| c.has_tag_name("Unknown")) {
            let i = index(&self.req(u, "index")?)?;
            let deps = u
                .attribute("dependencies")
                .map(|d| {
                    d.split_whitespace()
                        .map(index)
                        .collect::<Result<Vec<_>, _>>()
                })
                .transpose()?;
            if variables[i].causality != Causality::Output {
                return Err(self.err(format!(
                    "<ModelStructure><Outputs> lists {:?} (index {}), which is {}, not an \
                     output; <Outputs> must list exactly the outputs",
                    variables[i].name,
                    i + 1,
                    variables[i].causality
                )));
            }
            deps_of.push((i, deps));
        }
        Ok(deps_of)
    }
}

/// A start value written as the standard spells values of `var_type`.
fn start_value(var_type: VarType, s: &str) -> Option<StartValue> {
    match var_type {
        VarType::Real => s.trim().parse::<f64>().ok().map(StartValue::Real),
        VarType::Integer | VarType::Enumeration => {
            s.trim().parse::<i32>().ok().map(StartValue::Integer)
        }
        VarType::Boolean => match s.trim() {
            "true" | "1" => Some(StartValue::Boolean(true)),
            "false" | "0" => Some(StartValue::Boolean(false)),
            _ => None,
        },
        VarType::String => Some(StartValue::String(s.to_owned())),
    }
}

/// Up to three candidates closest to `name`, best first, by normalized Levenshtein
/// similarity (only those reasonably similar).
pub fn closest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut scored: Vec<(f64, &str)> = candidates
        .map(|c| {
            let sim = strsim::normalized_levenshtein(&name.to_lowercase(), &c.to_lowercase());
            // A candidate that contains the name (or the reverse) is a strong hint too.
            let contains = c.to_lowercase().contains(&name.to_lowercase())
                || name.to_lowercase().contains(&c.to_lowercase());
            (if contains { sim + 0.25 } else { sim }, c)
        })
        .filter(|(s, _)| *s >= 0.3)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(b.1)));
    scored
        .into_iter()
        .take(3)
        .map(|(_, c)| c.to_owned())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{g}" generationTool="hand">
  <CoSimulation modelIdentifier="lib" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="rad"/></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Angle"><Real quantity="Angle" unit="rad"/></SimpleType></TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="2" tolerance="1e-6"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="1" causality="input" canHandleMultipleSetPerTimeInstant="true"><Real start="0.5" unit="N.m"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output"><Real declaredType="Angle"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="3" causality="parameter" variability="fixed"><Integer start="4"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="4" causality="parameter" variability="fixed"><String start="hi"/></ScalarVariable>
    <ScalarVariable name="z" valueReference="5" causality="output"><Boolean/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2" dependencies=""/><Unknown index="5"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn parses_variables_units_and_dependencies() {
        let md = ModelDescription::parse(XML, "test").unwrap();
        assert_eq!(md.guid, "{g}");
        assert_eq!(md.co_simulation.as_ref().unwrap().model_identifier, "lib");
        assert!(md.co_simulation.as_ref().unwrap().can_handle_variable_step);
        let u = md.variable("u").unwrap();
        assert_eq!(u.unit.as_deref(), Some("N.m"));
        assert_eq!(u.start, Some(StartValue::Real(0.5)));
        assert_eq!(u.causality, Causality::Input);
        // Unit through declaredType.
        assert_eq!(md.variable("y").unwrap().unit.as_deref(), Some("rad"));
        assert_eq!(
            md.variable("n").unwrap().start,
            Some(StartValue::Integer(4))
        );
        assert_eq!(
            md.variable("s").unwrap().start,
            Some(StartValue::String("hi".into()))
        );
        // y lists no dependencies: no feedthrough; z lists none: depends on all.
        assert!(!md.output_depends_on(1, 0));
        assert!(md.output_depends_on(4, 0));
        assert_eq!(
            md.default_experiment.as_ref().unwrap().tolerance,
            Some(1e-6)
        );
    }

    #[test]
    fn rejects_bad_numbers_with_the_variable_name() {
        let bad = XML.replace("start=\"4\"", "start=\"four\"");
        let e = ModelDescription::parse(&bad, "test")
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"n\"") && e.contains("four"), "{e}");
    }

    #[test]
    fn initial_is_typed_defaulted_and_an_unknown_one_refused() {
        let with = XML.replace(
            "causality=\"output\"><Real declaredType",
            "causality=\"output\" initial=\"approx\"><Real declaredType",
        );
        let md = ModelDescription::parse(&with, "test").unwrap();
        let y = md.variable("y").unwrap();
        assert_eq!(
            (y.initial, y.effective_initial()),
            (Some(Initial::Approx), Some(Initial::Approx))
        );
        // Without the attribute: the standard's defaults (FMI 2.0, 2.2.7).
        let n = md.variable("n").unwrap();
        assert_eq!(
            (n.initial, n.effective_initial()),
            (None, Some(Initial::Exact))
        );
        assert_eq!(
            md.variable("z").unwrap().effective_initial(),
            Some(Initial::Calculated)
        );
        assert_eq!(md.variable("u").unwrap().effective_initial(), None);
        let bad = XML.replace(
            "causality=\"output\"><Boolean",
            "causality=\"output\" initial=\"guess\"><Boolean",
        );
        let e = ModelDescription::parse(&bad, "test")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("variable \"z\": unknown initial \"guess\""),
            "{e}"
        );
    }

    #[test]
    fn suggests_close_names() {
        let md = ModelDescription::parse(XML, "test").unwrap();
        let v = closest("thetta", ["theta", "theta_dot", "tau"].into_iter());
        assert_eq!(v[0], "theta");
        assert!(md.closest_names("uu").contains(&"u".to_owned()));
    }
}
