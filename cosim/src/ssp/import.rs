//! Reading an SSP 1.0 archive as a scenario: `orchestrator run|check FILE.ssp`, and
//! `extends = "FILE.ssp"` in a scenario that adds what SSP has no place for (the step,
//! the algorithm, what to record, metrics).
//!
//! The system becomes one scenario table, merged and checked like any scenario file:
//! each `<Component>` an instance `[fmu.NAME]` whose `path` names the FMU inside the
//! archive (`FILE.ssp#resources/x.fmu`, read by [`fmi2_host::Fmu::open`] without
//! unpacking the archive) or beside it; the `<Connections>` the connections of one run
//! named after the `<System>`; the parameter values of every `<ParameterBinding>`
//! (inline or in `.ssv` files, at the system or the component level, system level
//! winning as SSP 1.0 says) that component's `parameters`; `<DefaultExperiment>` the
//! experiment, with the step from the exo-cosim annotation if present. The run
//! records every output connector.
//!
//! Refused by name: SSP versions other than 1.0, nested systems, signal dictionaries,
//! components that are not FMUs or not co-simulation, parameter mappings, connector
//! units other than their variable's, `suppressUnitConversion` between different units,
//! parameter values in another unit than their variable's, and enumeration values by
//! name. Connections between different units convert (see [`fmi2_schema::units`]).

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use roxmltree::Node;

use super::{ANNOTATION_TYPE, NS_EXO, NS_SSD, NS_SSV};
use crate::error::{quoted, Error, Result};
use fmi2_schema::model_description::{ModelDescription, VarType};

/// Largest `SystemStructure.ssd` or `.ssv` read (bytes): a system description is
/// kilobytes; this only stops a zip bomb from being read whole.
pub const MAX_XML_BYTES: u64 = 16 << 20;

pub use fmi2_host::archive::ENTRY_SEPARATOR;

/// The scenario table of the SSP archive at `path` (see the module doc).
pub fn scenario_table(path: &Path) -> Result<toml::Table> {
    let mut archive = Archive::open(path)?;
    let ssd_text = archive.text("SystemStructure.ssd")?;
    let origin = format!("{}#SystemStructure.ssd", path.display());
    fmi2_schema::xml_depth::check_depth(&ssd_text).map_err(|e| bad(&origin, e))?;
    let doc = roxmltree::Document::parse(&ssd_text).map_err(|e| bad(&origin, e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "SystemStructureDescription"
        || root.tag_name().namespace() != Some(NS_SSD)
    {
        return Err(bad(
            &origin,
            format!(
                "root element is {:?} in namespace {:?}, expected ssd:SystemStructureDescription of SSP 1.0",
                root.tag_name().name(),
                root.tag_name().namespace().unwrap_or("")
            ),
        ));
    }
    match root.attribute("version") {
        Some("1.0") => {}
        v => {
            let v = v.map_or_else(|| "missing".to_owned(), quoted);
            return Err(bad(
                &origin,
                format!("version {v}: this master reads SSP 1.0 only"),
            ));
        }
    }
    let system = child(root, "System").ok_or_else(|| bad(&origin, "no <ssd:System>".into()))?;
    let system_name = req(system, "name", &origin)?;

    // Components, with their model descriptions (to know types, units and names).
    let mut components: BTreeMap<String, Component> = BTreeMap::new();
    if let Some(elements) = child(system, "Elements") {
        for e in elements.children().filter(Node::is_element) {
            let name = e.tag_name().name();
            match name {
                "Component" => {}
                "System" => {
                    return Err(bad(
                        &origin,
                        "nested <ssd:System> elements are not supported".into(),
                    ))
                }
                "SignalDictionaryReference" => {
                    return Err(bad(&origin, "signal dictionaries are not supported".into()))
                }
                other => {
                    return Err(bad(
                        &origin,
                        format!("unknown element <{other}> in <ssd:Elements>"),
                    ))
                }
            }
            let c_name = req(e, "name", &origin)?;
            let ctx = format!("{origin}: component {c_name:?}");
            let kind = e
                .attribute("type")
                .unwrap_or("application/x-fmu-sharedlibrary");
            if kind != "application/x-fmu-sharedlibrary" {
                return Err(bad(
                    &ctx,
                    format!("type {kind:?} is not an FMU; only FMU components are supported"),
                ));
            }
            match e.attribute("implementation").unwrap_or("any") {
                "any" | "CoSimulation" => {}
                other => {
                    return Err(bad(
                        &ctx,
                        format!(
                            "implementation {other:?}: this master runs co-simulation FMUs only"
                        ),
                    ))
                }
            }
            let source = req(e, "source", &ctx)?;
            let fmu_path = archive.resolve(&source, &ctx)?;
            let md = read_model_description(&fmu_path)?;
            if components.contains_key(&c_name) {
                return Err(bad(&ctx, "two components have this name".into()));
            }
            components.insert(
                c_name.clone(),
                Component {
                    path: fmu_path,
                    md,
                    node_parameters: Vec::new(),
                    outputs: Vec::new(),
                    connector_units: BTreeMap::new(),
                },
            );
            let comp = components.get_mut(&c_name).expect("just inserted");
            if let Some(conns) = child(e, "Connectors") {
                for c in conns
                    .children()
                    .filter(|n| n.has_tag_name((NS_SSD, "Connector")))
                {
                    let name = req(c, "name", &ctx)?;
                    let Some(var) = comp.md.variable(&name) else {
                        return Err(bad(
                            &ctx,
                            format!("connector {name:?} is no variable of {source}"),
                        ));
                    };
                    let kind = req(c, "kind", &ctx)?;
                    let expected = super::export::connector_kind(var);
                    if expected != Some(kind.as_str()) {
                        return Err(bad(
                            &ctx,
                            format!(
                                "connector {name:?} has kind {kind:?}, but the FMU's variable has causality {} (SSP 1.0: they must match)",
                                var.causality
                            ),
                        ));
                    }
                    if let Some(t) = c
                        .children()
                        .find(|n| n.is_element() && n.tag_name().namespace() == Some(super::NS_SSC))
                    {
                        let declared = t.tag_name().name();
                        let actual = match var.var_type {
                            VarType::Real => "Real",
                            VarType::Integer => "Integer",
                            VarType::Boolean => "Boolean",
                            VarType::String => "String",
                            VarType::Enumeration => "Enumeration",
                        };
                        if declared != actual {
                            return Err(bad(
                                &ctx,
                                format!("connector {name:?} is declared {declared} but the FMU's variable is {actual}"),
                            ));
                        }
                        if let Some(u) = t.attribute("unit") {
                            // A connector in another unit than its variable would need a
                            // conversion inside the component, which is not supported;
                            // between components, units convert (see the connections).
                            if var.unit.as_deref().is_some_and(|vu| vu != u) {
                                return Err(bad(
                                    &ctx,
                                    format!(
                                        "connector {name:?} declares unit {} but the FMU's variable has unit {}: a connector unit other than its variable's is not supported",
                                        quoted(u),
                                        quoted(var.unit.as_deref().unwrap_or_default())
                                    ),
                                ));
                            }
                            comp.connector_units.insert(name.clone(), u.to_owned());
                        }
                    }
                    if kind == "output" {
                        comp.outputs.push(name);
                    }
                }
            }
            if let Some(pb) = child(e, "ParameterBindings") {
                comp.node_parameters = bindings(pb, &mut archive, &ctx)?;
            }
        }
    }

    // Connections: names resolved now, so a connection to an unknown connector names it.
    let mut connections = Vec::new();
    if let Some(conns) = child(system, "Connections") {
        for c in conns
            .children()
            .filter(|n| n.has_tag_name((NS_SSD, "Connection")))
        {
            let end = |el: &str, co: &str| -> Result<(String, String)> {
                let Some(element) = c.attribute(el) else {
                    return Err(bad(
                        &origin,
                        format!("a connection to the system's own connector {:?} (system connectors are not supported)", c.attribute(co).unwrap_or("")),
                    ));
                };
                let connector = req(c, co, &origin)?;
                let Some(comp) = components.get(element) else {
                    return Err(bad(
                        &origin,
                        format!("connection from or to unknown element {element:?}"),
                    ));
                };
                if comp.md.variable(&connector).is_none() {
                    return Err(bad(
                        &origin,
                        format!("connection to unknown connector {element}.{connector}"),
                    ));
                }
                Ok((element.to_owned(), connector))
            };
            let (fe, fc) = end("startElement", "startConnector")?;
            let (te, tc) = end("endElement", "endConnector")?;
            let from_unit = unit_of(&components[&fe], &fc);
            let to_unit = unit_of(&components[&te], &tc);
            // Between different units the master converts, as SSP 1.0 defines, from the
            // FMUs' <UnitDefinitions> (the plan refuses units it cannot convert). With
            // suppressUnitConversion the value would have to be copied unconverted,
            // which the master does not do.
            let var_unit =
                |e: &str, n: &str| components[e].md.variable(n).and_then(|v| v.unit.clone());
            if from_unit.is_some()
                && to_unit.is_some()
                && from_unit != to_unit
                && (var_unit(&fe, &fc).is_none() || var_unit(&te, &tc).is_none())
            {
                return Err(bad(
                    &origin,
                    format!(
                        "connection {fe}.{fc} -> {te}.{tc} goes from unit {} to {}, but the FMU variables declare no unit to convert with (the master converts from the FMUs' <UnitDefinitions>)",
                        quoted(from_unit.as_deref().unwrap_or_default()),
                        quoted(to_unit.as_deref().unwrap_or_default())
                    ),
                ));
            }
            if from_unit.is_some()
                && to_unit.is_some()
                && from_unit != to_unit
                && c.attribute("suppressUnitConversion") == Some("true")
            {
                return Err(bad(
                    &origin,
                    format!(
                        "connection {fe}.{fc} -> {te}.{tc} goes from unit {} to {} with suppressUnitConversion=\"true\": copying a value unconverted between units is not supported",
                        quoted(from_unit.as_deref().unwrap_or_default()),
                        quoted(to_unit.as_deref().unwrap_or_default())
                    ),
                ));
            }
            if c.children().any(|n| {
                n.has_tag_name((super::NS_SSC, "LinearTransformation"))
                    || n.tag_name().name().ends_with("MappingTransformation")
            }) {
                return Err(bad(
                    &origin,
                    format!("connection {fe}.{fc} -> {te}.{tc}: transformations are not supported"),
                ));
            }
            connections.push(format!("{fe}.{fc} -> {te}.{tc}"));
        }
    }

    // Parameter values: component level first, then the system level over it.
    let system_params = match child(system, "ParameterBindings") {
        Some(pb) => bindings(
            pb,
            &mut archive,
            &format!("{origin}: system {system_name:?}"),
        )?,
        None => Vec::new(),
    };
    let mut fmu_table = toml::Table::new();
    let mut record = Vec::new();
    for (name, comp) in &components {
        let mut params = toml::Table::new();
        let mut apply = |pname: &str, value: &ParamValue, ctx: &str| -> Result<()> {
            let Some(var) = comp.md.variable(pname) else {
                // SSP 1.0: names that match no variable are ignored.
                return Ok(());
            };
            params.insert(pname.to_owned(), value.to_toml(var, ctx)?);
            Ok(())
        };
        for (p, v) in &comp.node_parameters {
            apply(
                p,
                v,
                &format!("{origin}: component {name:?}, parameter {p:?}"),
            )?;
        }
        let prefix = format!("{name}.");
        for (p, v) in &system_params {
            if let Some(rest) = p.strip_prefix(&prefix) {
                apply(rest, v, &format!("{origin}: system parameter {p:?}"))?;
            }
        }
        let mut spec = toml::Table::new();
        spec.insert(
            "path".into(),
            toml::Value::String(comp.path.to_string_lossy().into_owned()),
        );
        spec.insert("parameters".into(), toml::Value::Table(params));
        fmu_table.insert(name.clone(), toml::Value::Table(spec));
        record.extend(comp.outputs.iter().map(|o| format!("{name}.{o}")));
    }

    let mut experiment = toml::Table::new();
    if let Some(de) = child(root, "DefaultExperiment") {
        for (attr, key) in [("startTime", "start"), ("stopTime", "stop")] {
            if let Some(v) = de.attribute(attr) {
                experiment.insert(key.into(), toml::Value::Float(number(v, attr, &origin)?));
            }
        }
        let ours = de
            .descendants()
            .filter(|n| n.has_tag_name((super::NS_SSC, "Annotation")))
            .filter(|n| n.attribute("type") == Some(ANNOTATION_TYPE))
            .flat_map(|n| n.children())
            .find(|n| n.has_tag_name((NS_EXO, "Experiment")));
        if let Some(x) = ours {
            if let Some(v) = x.attribute("stepSize") {
                experiment.insert(
                    "step".into(),
                    toml::Value::Float(number(v, "stepSize", &origin)?),
                );
            }
            if let Some(v) = x.attribute("algorithm") {
                experiment.insert("algorithm".into(), toml::Value::String(v.to_owned()));
            }
            if let Some(v) = x.attribute("order") {
                let order = v
                    .split_whitespace()
                    .map(|s| toml::Value::String(s.to_owned()))
                    .collect();
                experiment.insert("order".into(), toml::Value::Array(order));
            }
        }
    }

    let mut run = toml::Table::new();
    run.insert("name".into(), toml::Value::String(system_name.clone()));
    if let Some(d) = system.attribute("description") {
        run.insert("description".into(), toml::Value::String(d.to_owned()));
    }
    run.insert(
        "instances".into(),
        toml::Value::Array(
            components
                .keys()
                .cloned()
                .map(toml::Value::String)
                .collect(),
        ),
    );
    run.insert(
        "connections".into(),
        toml::Value::Array(connections.into_iter().map(toml::Value::String).collect()),
    );
    run.insert(
        "record".into(),
        toml::Value::Array(record.into_iter().map(toml::Value::String).collect()),
    );

    let mut table = toml::Table::new();
    let name = root.attribute("name").unwrap_or(&system_name).to_owned();
    table.insert("name".into(), toml::Value::String(name));
    if let Some(d) = root.attribute("description") {
        table.insert("description".into(), toml::Value::String(d.to_owned()));
    }
    table.insert("experiment".into(), toml::Value::Table(experiment));
    table.insert("fmu".into(), toml::Value::Table(fmu_table));
    table.insert(
        "run".into(),
        toml::Value::Array(vec![toml::Value::Table(run)]),
    );
    Ok(table)
}

struct Component {
    path: PathBuf,
    md: ModelDescription,
    node_parameters: Vec<(String, ParamValue)>,
    outputs: Vec<String>,
    connector_units: BTreeMap<String, String>,
}

fn unit_of(c: &Component, connector: &str) -> Option<String> {
    c.connector_units
        .get(connector)
        .cloned()
        .or_else(|| c.md.variable(connector).and_then(|v| v.unit.clone()))
}

/// One `<ssv:Parameter>` value.
enum ParamValue {
    Real(f64, Option<String>),
    Integer(i64),
    Boolean(bool),
    String(String),
}

impl ParamValue {
    fn to_toml(
        &self,
        var: &fmi2_schema::model_description::Variable,
        ctx: &str,
    ) -> Result<toml::Value> {
        Ok(match self {
            ParamValue::Real(x, unit) => {
                if let (Some(u), Some(vu)) = (unit, &var.unit) {
                    if u != vu {
                        return Err(bad(ctx, format!("value in unit {u:?}, the variable's unit is {vu:?}: unit conversion of parameter values is not supported yet")));
                    }
                }
                toml::Value::Float(*x)
            }
            ParamValue::Integer(k) => toml::Value::Integer(*k),
            ParamValue::Boolean(b) => toml::Value::Boolean(*b),
            ParamValue::String(s) => toml::Value::String(s.clone()),
        })
    }
}

/// The parameter values of a `<ssd:ParameterBindings>`, later bindings over earlier.
fn bindings(pb: Node, archive: &mut Archive, ctx: &str) -> Result<Vec<(String, ParamValue)>> {
    let mut out: Vec<(String, ParamValue)> = Vec::new();
    for b in pb
        .children()
        .filter(|n| n.has_tag_name((NS_SSD, "ParameterBinding")))
    {
        let kind = b
            .attribute("type")
            .unwrap_or("application/x-ssp-parameter-set");
        if kind != "application/x-ssp-parameter-set" {
            return Err(bad(
                ctx,
                format!("parameter binding of type {kind:?} is not supported"),
            ));
        }
        if child(b, "ParameterMapping").is_some() {
            return Err(bad(ctx, "parameter mappings are not supported".into()));
        }
        if b.attribute("sourceBase") == Some("component") {
            return Err(bad(
                ctx,
                "sourceBase=\"component\" (a parameter file inside the FMU) is not supported"
                    .into(),
            ));
        }
        let prefix = b.attribute("prefix").unwrap_or("");
        let values = match (b.attribute("source"), child(b, "ParameterValues")) {
            (Some(src), None) => {
                let text = archive.text(src)?;
                let origin = format!("{}#{src}", archive.path.display());
                fmi2_schema::xml_depth::check_depth(&text).map_err(|e| bad(&origin, e))?;
                let doc =
                    roxmltree::Document::parse(&text).map_err(|e| bad(&origin, e.to_string()))?;
                parameter_set(doc.root_element(), &origin)?
            }
            (None, Some(inline)) => {
                let set = inline
                    .children()
                    .find(|n| n.has_tag_name((NS_SSV, "ParameterSet")))
                    .ok_or_else(|| {
                        bad(
                            ctx,
                            "<ssd:ParameterValues> holds no ssv:ParameterSet".into(),
                        )
                    })?;
                parameter_set(set, ctx)?
            }
            (Some(_), Some(_)) => {
                return Err(bad(
                    ctx,
                    "a parameter binding with both a source and inline values".into(),
                ))
            }
            (None, None) => {
                return Err(bad(
                    ctx,
                    "a parameter binding with neither a source nor inline values".into(),
                ))
            }
        };
        for (name, v) in values {
            let Some(name) = name.strip_prefix(prefix) else {
                continue;
            };
            out.retain(|(n, _)| n != name);
            out.push((name.to_owned(), v));
        }
    }
    Ok(out)
}

fn parameter_set(set: Node, origin: &str) -> Result<Vec<(String, ParamValue)>> {
    if !set.has_tag_name((NS_SSV, "ParameterSet")) {
        return Err(bad(
            origin,
            format!(
                "root element is {:?}, expected ssv:ParameterSet",
                set.tag_name().name()
            ),
        ));
    }
    if set.attribute("version") != Some("1.0") {
        return Err(bad(
            origin,
            format!(
                "version {:?}: SSP 1.0 parameter sets only",
                set.attribute("version")
            ),
        ));
    }
    let mut out = Vec::new();
    let Some(params) = set
        .children()
        .find(|c| c.has_tag_name((NS_SSV, "Parameters")))
    else {
        return Ok(out);
    };
    for p in params
        .children()
        .filter(|n| n.has_tag_name((NS_SSV, "Parameter")))
    {
        let name = req(p, "name", origin)?;
        let ctx = format!("{origin}: parameter {name:?}");
        let v = p
            .children()
            .find(Node::is_element)
            .ok_or_else(|| bad(&ctx, "no value".into()))?;
        let text = req(v, "value", &ctx)?;
        let value = match v.tag_name().name() {
            "Real" => ParamValue::Real(
                number(&text, "value", &ctx)?,
                v.attribute("unit").map(str::to_owned),
            ),
            "Integer" => ParamValue::Integer(text.trim().parse().map_err(|_| {
                bad(
                    &ctx,
                    format!("{} is not an integer", crate::error::quoted(&text)),
                )
            })?),
            "Boolean" => ParamValue::Boolean(match text.trim() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => {
                    return Err(bad(
                        &ctx,
                        format!("{} is not a boolean", crate::error::quoted(&text)),
                    ))
                }
            }),
            "String" => ParamValue::String(text),
            other => {
                return Err(bad(
                    &ctx,
                    format!("values of type {other} are not supported"),
                ))
            }
        };
        out.push((name, value));
    }
    Ok(out)
}

/// An open `.ssp`.
struct Archive {
    path: PathBuf,
    zip: zip::ZipArchive<std::fs::File>,
}

impl Archive {
    fn open(path: &Path) -> Result<Self> {
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let zip = zip::ZipArchive::new(file).map_err(|e| Error::Archive {
            path: path.to_owned(),
            message: format!("not a valid SSP archive: {e}"),
        })?;
        // Absolute, so the FMU paths made from it resolve the same from any scenario
        // folder (a scenario that extends this archive may live elsewhere).
        let path = path.canonicalize().map_err(|e| Error::io(path, e))?;
        Ok(Self { path, zip })
    }

    fn bytes(&mut self, entry: &str, limit: u64) -> Result<Vec<u8>> {
        let name = entry.trim_start_matches("./");
        let mut f = self.zip.by_name(name).map_err(|_| Error::Archive {
            path: self.path.clone(),
            message: format!("no entry {entry:?} in the archive"),
        })?;
        if f.size() > limit {
            return Err(Error::Archive {
                path: self.path.clone(),
                message: format!(
                    "entry {entry:?} is {} bytes, more than the {limit} allowed",
                    f.size()
                ),
            });
        }
        let mut buf = Vec::new();
        f.by_ref()
            .take(limit.saturating_add(1))
            .read_to_end(&mut buf)
            .map_err(|e| Error::io(&self.path, e))?;
        Ok(buf)
    }

    fn text(&mut self, entry: &str) -> Result<String> {
        let bytes = self.bytes(entry, MAX_XML_BYTES)?;
        String::from_utf8(bytes).map_err(|_| Error::Archive {
            path: self.path.clone(),
            message: format!("entry {entry:?} is not UTF-8"),
        })
    }

    /// Where a component's `source` is: inside the archive (`ARCHIVE#ENTRY`), else a
    /// file beside the archive.
    fn resolve(&mut self, source: &str, ctx: &str) -> Result<PathBuf> {
        if source.contains("://") && !source.starts_with("file://") {
            return Err(bad(
                ctx,
                format!("source {source:?}: only relative paths are supported"),
            ));
        }
        let rel = source.trim_start_matches("./");
        if self.zip.by_name(rel).is_ok() {
            return Ok(PathBuf::from(format!(
                "{}{ENTRY_SEPARATOR}{rel}",
                self.path.display()
            )));
        }
        let beside = self.path.parent().unwrap_or(Path::new(".")).join(rel);
        if beside.is_file() {
            return Ok(beside);
        }
        Err(bad(
            ctx,
            format!(
                "source {source:?} is neither in the archive nor at {}",
                beside.display()
            ),
        ))
    }
}

fn read_model_description(fmu: &Path) -> Result<ModelDescription> {
    let bytes = match fmi2_host::archive::nested_entry(fmu) {
        Some(b) => b?,
        None => std::fs::read(fmu).map_err(|e| Error::io(fmu, e))?,
    };
    let mut zip =
        zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(|e| Error::Archive {
            path: fmu.to_owned(),
            message: e.to_string(),
        })?;
    let mut entry = zip
        .by_name("modelDescription.xml")
        .map_err(|_| Error::Archive {
            path: fmu.to_owned(),
            message: "no modelDescription.xml".into(),
        })?;
    // The limit of an unpacked FMU's description, one byte past it read so that a
    // larger one is refused by name rather than cut.
    let limit = fmi2_host::fmu::MAX_MODEL_DESCRIPTION_BYTES;
    let mut xml = String::new();
    entry
        .by_ref()
        .take(limit + 1)
        .read_to_string(&mut xml)
        .map_err(|e| Error::io(fmu, e))?;
    if xml.len() as u64 > limit {
        return Err(fmi2_host::Error::TooLarge {
            path: fmu.to_owned(),
            what: "modelDescription.xml",
            limit,
        }
        .into());
    }
    Ok(ModelDescription::parse(&xml, &fmu.display().to_string())?)
}

fn child<'a, 'i>(n: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name((NS_SSD, name)))
}

fn req(n: Node, attr: &str, ctx: &str) -> Result<String> {
    n.attribute(attr).map(str::to_owned).ok_or_else(|| {
        bad(
            ctx,
            format!("<{}> has no attribute {attr:?}", n.tag_name().name()),
        )
    })
}

fn number(v: &str, attr: &str, ctx: &str) -> Result<f64> {
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| {
            bad(
                ctx,
                format!("{attr}={} is not a finite number", crate::error::quoted(v)),
            )
        })
}

fn bad(ctx: &str, message: String) -> Error {
    Error::Invalid {
        context: ctx.to_owned(),
        message,
    }
}
