//! `orchestrator info FMU`: capabilities and variables as a table; `orchestrator info
//! FILE.ssp`: the system's components, each FMU described the same way.

use std::path::Path;

use crate::error::Result;
use fmi2_host::Fmu;

/// What `info` prints for an SSP archive: the system (its components and the
/// connections, parameter values and experiment it declares, as `run FILE.ssp` would
/// read them), then each component's FMU as [`describe`] gives it.
pub fn describe_ssp(path: &Path) -> Result<String> {
    let table = crate::ssp::import::scenario_table(path)?;
    let mut s = format!("SSP               {}\n", path.display());
    // The SystemStructureDescription's name, then its <System>'s (the run's name).
    if let Some(name) = table.get("name").and_then(|v| v.as_str()) {
        s += &format!("name              {name}\n");
    }
    let runs = table.get("run").and_then(|v| v.as_array());
    for run in runs.into_iter().flatten() {
        if let Some(name) = run.get("name").and_then(|v| v.as_str()) {
            s += &format!("system            {name}\n");
        }
    }
    if let Some(e) = table.get("experiment").and_then(|v| v.as_table()) {
        let f = |k: &str| e.get(k).map_or("-".to_owned(), |v| v.to_string());
        s += &format!(
            "experiment        start {}, stop {}, step {}\n",
            f("start"),
            f("stop"),
            f("step")
        );
    }
    let fmus = table.get("fmu").and_then(|v| v.as_table());
    for run in runs.into_iter().flatten() {
        let count = |k: &str| run.get(k).and_then(|v| v.as_array()).map_or(0, Vec::len);
        s += &format!(
            "connections       {}, {} variables recorded\n",
            count("connections"),
            count("record")
        );
    }
    let mut components = Vec::new();
    for (name, f) in fmus.into_iter().flatten() {
        let Some(p) = f.get("path").and_then(|v| v.as_str()) else {
            continue;
        };
        let parameters = f
            .get("parameters")
            .and_then(|v| v.as_table())
            .map_or(0, |t| t.len());
        s += &format!("component         {name}: {p}, {parameters} parameter values\n");
        components.push(p.to_owned());
    }
    for p in components {
        let fmu = Fmu::open(Path::new(&p))?;
        s += "\n";
        s += &describe(&fmu);
    }
    Ok(s)
}

/// The text `info` prints.
pub fn describe(fmu: &Fmu) -> String {
    let md = &fmu.model_description;
    let cs = md.co_simulation.as_ref().expect("checked when opened");
    let yes = |b: bool| if b { "yes" } else { "no" };
    let mut s = String::new();
    s += &format!("FMU               {}\n", fmu.path.display());
    s += &format!("model name        {}\n", md.model_name);
    s += &format!("FMI version       {}\n", md.fmi_version);
    s += &format!("GUID              {}\n", md.guid);
    if let Some(t) = &md.generation_tool {
        s += &format!("generation tool   {t}\n");
    }
    if let Some(d) = &md.description {
        s += &format!("description       {d}\n");
    }
    s += &format!("model identifier  {}\n", cs.model_identifier);
    s += &format!(
        "binary            {}\n",
        match fmu.binary_path() {
            Ok(p) => p
                .strip_prefix(&fmu.root)
                .unwrap_or(&p)
                .display()
                .to_string(),
            Err(e) => format!("missing: {e}"),
        }
    );
    s += &format!(
        "interfaces        co-simulation{}\n",
        if md.model_exchange {
            ", model exchange"
        } else {
            ""
        }
    );
    s += &format!(
        "capabilities      variable step {}, interpolate inputs {}, get/set state {}, serialize state {}, \
         directional derivatives {}, async {}, only once per process {}\n",
        yes(cs.can_handle_variable_step),
        yes(cs.can_interpolate_inputs),
        yes(cs.can_get_set_state),
        yes(cs.can_serialize_state),
        yes(cs.provides_directional_derivative),
        yes(cs.can_run_asynchronously),
        yes(cs.only_once_per_process),
    );
    if let Some(de) = &md.default_experiment {
        let f = |v: Option<f64>| v.map_or("-".to_owned(), |v| v.to_string());
        s += &format!(
            "default experiment start {}, stop {}, tolerance {}, step {}\n",
            f(de.start_time),
            f(de.stop_time),
            f(de.tolerance),
            f(de.step_size)
        );
    }
    let w = md
        .variables
        .iter()
        .map(|v| v.name.len())
        .max()
        .unwrap_or(4)
        .max(4);
    s += &format!(
        "\n{:<w$}  {:>6}  {:<19}  {:<10}  {:<11}  {:<10}  {:>12}  {}\n",
        "name", "vr", "causality", "variability", "type", "unit", "start", "description"
    );
    for v in &md.variables {
        s += &format!(
            "{:<w$}  {:>6}  {:<19}  {:<10}  {:<11}  {:<10}  {:>12}  {}\n",
            v.name,
            v.value_reference,
            v.causality.to_string(),
            v.variability.to_string(),
            v.var_type.to_string(),
            v.unit.as_deref().unwrap_or("-"),
            v.start.as_ref().map_or("-".to_owned(), |x| x.to_string()),
            v.description.as_deref().unwrap_or("")
        );
    }
    s
}
