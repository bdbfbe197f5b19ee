//! `orchestrator export-ssp`: one run of a scenario as an SSP 1.0 archive.
//!
//! The run is planned exactly as `check` plans it (every name, type, causality and unit
//! resolved against the FMUs), and the plan, not the scenario text, is written out, so
//! the archive holds what the orchestrator would run: the effective parameter values
//! after every override, and the shared sources that apply to the run.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::xml_out::XmlOut;
use super::{ANNOTATION_TYPE, NS_EXO, NS_SSC, NS_SSD, NS_SSV};
use crate::error::{Error, Result};
use crate::plan::{effective_run, plan_run, Column, RunPlan, VarRef};
use crate::runner::open_fmus;
use crate::scenario::{Algorithm, Scenario};
use crate::signal::{Signal, Value};
use fmi2_host::Fmu;
use fmi2_schema::model_description::{BaseUnit, Causality, ModelDescription, VarType, Variable};

/// What [`export_run`] wrote.
#[derive(Clone, Debug)]
pub struct Exported {
    /// The `.ssp` archive.
    pub path: PathBuf,
    /// Components (instances).
    pub components: usize,
    /// Connections.
    pub connections: usize,
    /// Parameter values in the `.ssv` (parameters and constant inputs).
    pub parameters: usize,
    /// What the archive leaves out and why (recorded master signals, locals).
    pub notes: Vec<String>,
}

/// Writes run `run_name` of `scenario` to `out` as an SSP 1.0 archive: the
/// `SystemStructure.ssd`, each FMU under `resources/`, and the parameter values in
/// `resources/<run>.ssv`, bound at the system level. The archive is written under a
/// temporary name beside `out` and renamed when complete.
pub fn export_run(scenario: &Scenario, run_name: &str, out: &Path) -> Result<Exported> {
    let ctx = format!("export-ssp --run {run_name:?}");
    let Some(spec) = scenario.run.iter().find(|r| r.name == run_name) else {
        let names: Vec<&str> = scenario.run.iter().map(|r| r.name.as_str()).collect();
        return Err(Error::Invalid {
            context: ctx,
            message: format!("no run of this name; the scenario has {}", names.join(", ")),
        });
    };
    if !spec.use_identified.is_empty() {
        return Err(Error::Invalid {
            context: ctx,
            message: format!(
                "the run uses identified values ({}); SSP has no identification step: give the \
                 values as parameters of the run and export that",
                spec.use_identified.join(", ")
            ),
        });
    }
    let run = effective_run(scenario, spec, None)?;
    let fmus = open_fmus(scenario, &run)?;
    let mds: Vec<&ModelDescription> = fmus.iter().map(|f| &f.model_description).collect();
    let plan = plan_run(scenario, &run, &mds)?;

    let unsupported: Vec<String> = plan
        .sources
        .iter()
        .filter(|s| !matches!(s.signal, Signal::Constant(_)))
        .map(|s| {
            format!(
                "{} ({})",
                var_name(&plan, &mds, s.to),
                signal_kind(&s.signal)
            )
        })
        .collect();
    if !unsupported.is_empty() {
        return Err(Error::Invalid {
            context: ctx,
            message: format!(
                "SSP 1.0 cannot express these sources (only constants, as start values): {}",
                unsupported.join(", ")
            ),
        });
    }

    let system = System::from_plan(&plan, &fmus)?;
    let ssv_name = format!("resources/{}.ssv", plan.name);
    let ssd = system.ssd(scenario, &plan, &ssv_name);
    let ssv = system.ssv(&plan);

    let tmp = temporary_beside(out)?;
    let written = write_archive(&tmp, &ssd, &ssv_name, &ssv, &system.resources)
        .and_then(|()| fs::rename(&tmp, out).map_err(|e| Error::io(out, e)));
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written?;
    Ok(Exported {
        path: out.to_owned(),
        components: system.components.len(),
        connections: plan.connections.len(),
        parameters: system.parameters.len(),
        notes: system.notes,
    })
}

/// The system as SSP sees it, built from a plan.
struct System<'a> {
    /// Per instance: name, resource path in the archive, connectors (variable indices).
    components: Vec<ComponentOut<'a>>,
    /// Archive path -> FMU on disk.
    resources: BTreeMap<String, PathBuf>,
    /// (instance, variable index, value): the `.ssv` entries.
    parameters: Vec<(usize, usize, Value)>,
    /// Units used by Real connectors: name -> definition.
    units: BTreeMap<String, BaseUnit>,
    notes: Vec<String>,
}

struct ComponentOut<'a> {
    name: &'a str,
    source: String,
    md: &'a ModelDescription,
    connectors: BTreeSet<usize>,
}

impl<'a> System<'a> {
    fn from_plan(plan: &'a RunPlan, fmus: &'a [Fmu]) -> Result<Self> {
        let mut notes = Vec::new();
        let mut resources = BTreeMap::new();
        let mut by_file: BTreeMap<PathBuf, String> = BTreeMap::new();
        let mut components: Vec<ComponentOut> = plan
            .instances
            .iter()
            .zip(fmus)
            .map(|(ip, fmu)| {
                let source = by_file
                    .entry(fmu.path.clone())
                    .or_insert_with(|| {
                        let stem = fmu
                            .path
                            .file_stem()
                            .map(|s| s.to_string_lossy().into_owned())
                            .unwrap_or_else(|| ip.name.clone());
                        let mut name = format!("resources/{stem}.fmu");
                        let mut k = 2;
                        while resources.contains_key(&name) {
                            name = format!("resources/{stem}_{k}.fmu");
                            k += 1;
                        }
                        resources.insert(name.clone(), fmu.path.clone());
                        name
                    })
                    .clone();
                ComponentOut {
                    name: &ip.name,
                    source,
                    md: &fmu.model_description,
                    connectors: BTreeSet::new(),
                }
            })
            .collect();

        let mut parameters = Vec::new();
        for (i, ip) in plan.instances.iter().enumerate() {
            for (var, value) in &ip.settings {
                parameters.push((i, *var, value.clone()));
            }
        }
        for s in &plan.sources {
            if let Signal::Constant(v) = &s.signal {
                parameters.push((s.to.instance, s.to.var, v.clone()));
            }
        }
        // One value per variable: a source replaces a setting of the same input.
        let mut seen = BTreeSet::new();
        parameters.reverse();
        parameters.retain(|(i, v, _)| seen.insert((*i, *v)));
        parameters.reverse();

        let mut used: Vec<VarRef> = Vec::new();
        for c in &plan.connections {
            used.push(c.from);
            used.push(c.to);
        }
        // Bound parameters become connectors too (the component's interface); a bound
        // input that nothing connects does not: its value is a start value set by the
        // binding (which names FMU variables, connector or not), and an input connector
        // with no connection is one that SSP tools expect to be driven (fmpy's
        // simulate_ssp fails on one).
        used.extend(
            parameters
                .iter()
                .filter(|(i, v, _)| mds_of(fmus, *i).variables[*v].causality != Causality::Input)
                .map(|(i, v, _)| VarRef {
                    instance: *i,
                    var: *v,
                }),
        );
        for (name, col) in &plan.columns {
            match col {
                Column::Var(r) if is_unconnected_input(plan, fmus, *r) => {}
                Column::Var(r) => used.push(*r),
                Column::Signal(_) => notes.push(format!(
                    "{name}: a master signal, recorded by the orchestrator only (SSP has no signal sources)"
                )),
            }
        }
        for r in used {
            let c = &mut components[r.instance];
            let v = &c.md.variables[r.var];
            if connector_kind(v).is_some() {
                c.connectors.insert(r.var);
            } else {
                notes.push(format!(
                    "{}.{}: causality {} has no SSP connector kind; not exported",
                    c.name, v.name, v.causality
                ));
            }
        }

        let mut units: BTreeMap<String, BaseUnit> = BTreeMap::new();
        for c in &components {
            for &var in &c.connectors {
                let v = &c.md.variables[var];
                let Some(unit) = v.unit.as_ref().filter(|_| v.var_type == VarType::Real) else {
                    continue;
                };
                let def =
                    c.md.unit_definitions
                        .iter()
                        .find(|d| &d.name == unit)
                        .and_then(|d| d.base_unit);
                match (def, units.get(unit)) {
                    (Some(d), Some(prev)) if *prev != d => {
                        return Err(Error::Invalid {
                            context: format!("export-ssp: unit {unit:?}"),
                            message: format!(
                                "two FMUs define it with different base units ({}: {d:?}, earlier: {prev:?})",
                                c.name
                            ),
                        })
                    }
                    (Some(d), _) => {
                        units.insert(unit.clone(), d);
                    }
                    (None, _) => {}
                }
            }
        }
        Ok(Self {
            components,
            resources,
            parameters,
            units,
            notes,
        })
    }

    /// `SystemStructure.ssd`.
    fn ssd(&self, scenario: &Scenario, plan: &RunPlan, ssv_name: &str) -> String {
        let mut x = XmlOut::new();
        let name = match &scenario.name {
            Some(s) => format!("{s}.{}", plan.name),
            None => plan.name.clone(),
        };
        let tool = concat!("exo-cosim orchestrator ", env!("CARGO_PKG_VERSION"));
        x.open(
            "ssd:SystemStructureDescription",
            &[
                ("xmlns:ssd", NS_SSD),
                ("xmlns:ssc", NS_SSC),
                ("xmlns:ssv", NS_SSV),
                ("version", "1.0"),
                ("name", &name),
                ("generationTool", tool),
            ],
        );
        x.open("ssd:System", &[("name", &plan.name)]);
        // TElement's ParameterBindings come before TSystem's Elements in the schema.
        if !self.parameters.is_empty() {
            x.open("ssd:ParameterBindings", &[]);
            x.empty(
                "ssd:ParameterBinding",
                &[
                    ("type", "application/x-ssp-parameter-set"),
                    ("source", ssv_name),
                ],
            );
            x.close();
        }
        x.open("ssd:Elements", &[]);
        for c in &self.components {
            x.open(
                "ssd:Component",
                &[
                    ("name", c.name),
                    ("type", "application/x-fmu-sharedlibrary"),
                    ("source", &c.source),
                ],
            );
            if !c.connectors.is_empty() {
                x.open("ssd:Connectors", &[]);
                for &var in &c.connectors {
                    let v = &c.md.variables[var];
                    let kind = connector_kind(v).expect("only connectable variables kept");
                    x.open("ssd:Connector", &[("name", &v.name), ("kind", kind)]);
                    match v.var_type {
                        VarType::Real => {
                            match v.unit.as_ref().filter(|u| self.units.contains_key(*u)) {
                                Some(u) => x.empty("ssc:Real", &[("unit", u)]),
                                None => x.empty("ssc:Real", &[]),
                            }
                        }
                        VarType::Integer => x.empty("ssc:Integer", &[]),
                        VarType::Boolean => x.empty("ssc:Boolean", &[]),
                        VarType::String => x.empty("ssc:String", &[]),
                        // The type comes from the FMU (SSP 1.0: "for FMU components the type of
                        // the underlying variable would be used"); writing ssc:Enumeration would
                        // need the enumeration's items in <ssd:Enumerations>.
                        VarType::Enumeration => {}
                    }
                    x.close();
                }
                x.close();
            }
            x.close();
        }
        x.close();
        if !plan.connections.is_empty() {
            x.open("ssd:Connections", &[]);
            for c in &plan.connections {
                let from = &self.components[c.from.instance];
                let to = &self.components[c.to.instance];
                x.empty(
                    "ssd:Connection",
                    &[
                        ("startElement", from.name),
                        ("startConnector", &from.md.variables[c.from.var].name),
                        ("endElement", to.name),
                        ("endConnector", &to.md.variables[c.to.var].name),
                    ],
                );
            }
            x.close();
        }
        x.close(); // System
        if !self.units.is_empty() {
            x.open("ssd:Units", &[]);
            for (name, b) in &self.units {
                x.open("ssc:Unit", &[("name", name)]);
                x.empty_owned("ssc:BaseUnit", &base_unit_attrs(b));
                x.close();
            }
            x.close();
        }
        let stop = plan.time(plan.steps);
        x.open(
            "ssd:DefaultExperiment",
            &[("startTime", &real(plan.start)), ("stopTime", &real(stop))],
        );
        x.open("ssd:Annotations", &[]);
        x.open("ssc:Annotation", &[("type", ANNOTATION_TYPE)]);
        let order: Vec<&str> = plan
            .order
            .iter()
            .map(|&i| self.components[i].name)
            .collect();
        x.empty(
            "exo:Experiment",
            &[
                ("xmlns:exo", NS_EXO),
                ("stepSize", &real(plan.step)),
                (
                    "algorithm",
                    match plan.algorithm {
                        Algorithm::Jacobi => "jacobi",
                        Algorithm::GaussSeidel => "gauss-seidel",
                    },
                ),
                ("order", &order.join(" ")),
            ],
        );
        x.close();
        x.close();
        x.close(); // DefaultExperiment
        x.close();
        x.finish()
    }

    /// The `.ssv` with every parameter value, named `instance.variable` (SSP 1.0's
    /// hierarchical names for a binding at the system level).
    fn ssv(&self, plan: &RunPlan) -> String {
        let mut x = XmlOut::new();
        x.open(
            "ssv:ParameterSet",
            &[
                ("xmlns:ssv", NS_SSV),
                ("xmlns:ssc", NS_SSC),
                ("version", "1.0"),
                ("name", &plan.name),
            ],
        );
        x.open("ssv:Parameters", &[]);
        for (i, var, value) in &self.parameters {
            let c = &self.components[*i];
            let v = &c.md.variables[*var];
            x.open(
                "ssv:Parameter",
                &[("name", &format!("{}.{}", c.name, v.name))],
            );
            match value {
                Value::Real(r) => match v.unit.as_ref().filter(|u| self.units.contains_key(*u)) {
                    Some(u) => x.empty("ssv:Real", &[("value", &real(*r)), ("unit", u)]),
                    None => x.empty("ssv:Real", &[("value", &real(*r))]),
                },
                Value::Integer(k) => x.empty("ssv:Integer", &[("value", &k.to_string())]),
                Value::Boolean(b) => x.empty("ssv:Boolean", &[("value", &b.to_string())]),
                Value::String(s) => x.empty("ssv:String", &[("value", s)]),
            }
            x.close();
        }
        x.close();
        // The units the values name, as the .ssv may be read on its own.
        let used: BTreeSet<&String> = self
            .parameters
            .iter()
            .filter(|(_, _, value)| matches!(value, Value::Real(_)))
            .filter_map(|(i, var, _)| self.components[*i].md.variables[*var].unit.as_ref())
            .filter(|u| self.units.contains_key(*u))
            .collect();
        if !used.is_empty() {
            x.open("ssv:Units", &[]);
            for (name, b) in self.units.iter().filter(|(n, _)| used.contains(n)) {
                x.open("ssc:Unit", &[("name", name)]);
                x.empty_owned("ssc:BaseUnit", &base_unit_attrs(b));
                x.close();
            }
            x.close();
        }
        x.close();
        x.finish()
    }
}

fn mds_of(fmus: &[Fmu], i: usize) -> &ModelDescription {
    &fmus[i].model_description
}

fn is_unconnected_input(plan: &RunPlan, fmus: &[Fmu], r: VarRef) -> bool {
    mds_of(fmus, r.instance).variables[r.var].causality == Causality::Input
        && !plan.connections.iter().any(|c| c.to == r)
}

/// The SSP connector kind of an FMI 2.0 variable (SSP 1.0: for FMI 2.0 "the causality
/// of the variable must match the kind of the connector"); `None` for locals and the
/// independent variable, which SSP cannot connect.
pub(crate) fn connector_kind(v: &Variable) -> Option<&'static str> {
    Some(match v.causality {
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Local | Causality::Independent => return None,
    })
}

fn base_unit_attrs(b: &BaseUnit) -> Vec<(&'static str, String)> {
    let mut attrs: Vec<(&'static str, String)> = BaseUnit::EXPONENT_NAMES
        .iter()
        .zip(b.exponents)
        .filter(|(_, e)| *e != 0)
        .map(|(n, e)| (*n, e.to_string()))
        .collect();
    if b.factor != 1.0 {
        attrs.push(("factor", real(b.factor)));
    }
    if b.offset != 0.0 {
        attrs.push(("offset", real(b.offset)));
    }
    attrs
}

/// Shortest text that reads back as the same f64 (xs:double accepts Rust's form).
fn real(x: f64) -> String {
    format!("{x:?}")
}

fn var_name(plan: &RunPlan, mds: &[&ModelDescription], r: VarRef) -> String {
    format!(
        "{}.{}",
        plan.instances[r.instance].name, mds[r.instance].variables[r.var].name
    )
}

fn signal_kind(s: &Signal) -> &'static str {
    match s {
        Signal::Constant(_) => "constant",
        Signal::Sine { .. } => "sine",
        Signal::MultiSine { .. } => "multisine",
        Signal::Table { .. } => "table",
    }
}

/// A new file name in `out`'s folder, not yet existing.
fn temporary_beside(out: &Path) -> Result<PathBuf> {
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(Error::Invalid {
            context: format!("export-ssp --out {}", out.display()),
            message: format!("the folder {} does not exist", dir.display()),
        });
    }
    let file = out
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(dir.join(format!(".{file}.{}.tmp", std::process::id())))
}

fn write_archive(
    path: &Path,
    ssd: &str,
    ssv_name: &str,
    ssv: &str,
    resources: &BTreeMap<String, PathBuf>,
) -> Result<()> {
    let io = |e: std::io::Error| Error::io(path, e);
    let zerr = |e: zip::result::ZipError| Error::io(path, std::io::Error::other(e));
    let file = fs::File::create(path).map_err(io)?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("SystemStructure.ssd", opts).map_err(zerr)?;
    zip.write_all(ssd.as_bytes()).map_err(io)?;
    zip.start_file(ssv_name, opts).map_err(zerr)?;
    zip.write_all(ssv.as_bytes()).map_err(io)?;
    for (name, fmu) in resources {
        zip.start_file(name.as_str(), opts).map_err(zerr)?;
        if fmu.is_dir() {
            // An unpacked FMU: pack it, as the archive must hold .fmu files.
            let packed = pack_folder(fmu)?;
            zip.write_all(&packed).map_err(io)?;
        } else {
            let mut f = fs::File::open(fmu).map_err(|e| Error::io(fmu, e))?;
            std::io::copy(&mut f, &mut zip).map_err(io)?;
        }
    }
    zip.finish().map_err(zerr)?.sync_all().map_err(io)?;
    Ok(())
}

/// Zips an unpacked FMU folder in memory.
fn pack_folder(root: &Path) -> Result<Vec<u8>> {
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut zip = zip::ZipWriter::new(&mut buf);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let zerr = |e: zip::result::ZipError| Error::io(root, std::io::Error::other(e));
    let mut stack = vec![root.to_owned()];
    let mut files = Vec::new();
    while let Some(dir) = stack.pop() {
        for entry in fs::read_dir(&dir).map_err(|e| Error::io(&dir, e))? {
            let p = entry.map_err(|e| Error::io(&dir, e))?.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.push(p);
            }
        }
    }
    files.sort();
    for p in files {
        let rel = p.strip_prefix(root).expect("under root");
        let name = rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy())
            .collect::<Vec<_>>()
            .join("/");
        zip.start_file(name, opts).map_err(zerr)?;
        let mut f = fs::File::open(&p).map_err(|e| Error::io(&p, e))?;
        std::io::copy(&mut f, &mut zip).map_err(|e| Error::io(&p, e))?;
    }
    zip.finish().map_err(zerr)?;
    Ok(buf.into_inner())
}
