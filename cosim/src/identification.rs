//! Identification stages: a fit on the recorded rows (CSV or table) of one run whose
//! quantities set parameters of the runs after it (`[[identification]]` in a scenario,
//! `use_identified` in a run).
//!
//! The library knows the stage, not the models: what is fitted, and how, is a
//! [`Method`], and a scenario's `model = "..."` names one of the [`Methods`] the
//! program composing the library registers (the `orchestrator` binary registers the
//! elbow experiment's rigid pendulum). The stage itself is generic: the run it is
//! fitted on must come before the runs that use it, `assign` maps
//! `"instance.variable"` to one of the method's quantities, `check` resolves the
//! recorded columns the fit needs, the result goes into `summary.json` under
//! `identified`, and a sweep gets each quantity as a metric column.

use std::collections::BTreeMap;
use std::fmt;
use std::sync::Arc;

use serde::{Deserialize, Serialize, Serializer};

use crate::error::{Error, Result};
use crate::table::Source;

/// `[[identification]]`: a fit on the CSV of one run. The keys besides `name`, `run`,
/// `model` and `assign` are the method's own, in `options`.
#[derive(Clone, Debug, Deserialize)]
pub struct IdentificationSpec {
    /// Name, used by `use_identified` of later runs and as the key in summary.json.
    pub name: String,
    /// The run whose recorded movement is fitted (it must come before the runs that
    /// use the result).
    pub run: String,
    /// The method, by its [`Method::name`].
    pub model: String,
    /// Parameters of later runs set from the result, `"instance.variable" = quantity`,
    /// where quantity is one of the method's [`Method::quantities`].
    #[serde(default)]
    pub assign: BTreeMap<String, String>,
    /// The method's own keys.
    #[serde(flatten)]
    pub options: toml::Table,
}

impl IdentificationSpec {
    /// The context of this stage's messages.
    pub fn context(&self) -> String {
        format!("identification {:?}", self.name)
    }
}

/// A model that can be fitted to a recorded run.
pub trait Method: Send + Sync {
    /// Its name in `model = "..."`.
    fn name(&self) -> &'static str;
    /// The quantities a fit yields, in the order of a sweep's metric columns.
    fn quantities(&self) -> &'static [&'static str];
    /// Reads and checks the spec's method keys (`spec.options`), naming the stage in
    /// any error.
    fn configure(&self, spec: &IdentificationSpec) -> Result<Box<dyn Fit>>;
}

/// One configured fit.
pub trait Fit: Send + Sync {
    /// The recorded columns it reads (checked against the run before anything runs).
    fn columns(&self) -> Vec<String>;
    /// Fits on a run's rows: its CSV, or the table a sweep case kept in memory.
    fn fit(&self, rows: Source<'_>) -> Result<Fitted>;
}

/// What a fit found.
#[derive(Clone, Debug, PartialEq)]
pub struct Fitted {
    /// Every one of the method's quantities.
    pub quantities: BTreeMap<String, f64>,
    /// The fields written to `summary.json` (besides `run` and `model`).
    pub report: serde_json::Map<String, serde_json::Value>,
    /// One line for `fmu.log`.
    pub note: String,
    /// The lines of the terminal summary, after `identification "name" on run "run"`.
    pub summary: String,
}

/// The result of an identification stage.
#[derive(Clone, Debug, PartialEq)]
pub struct Identified {
    /// The run it was fitted on.
    pub run: String,
    /// The method's name.
    pub model: String,
    /// The fit.
    pub fitted: Fitted,
}

impl Identified {
    /// A quantity by name.
    pub fn quantity(&self, q: &str) -> Option<f64> {
        self.fitted.quantities.get(q).copied()
    }
}

impl Serialize for Identified {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut map = self.fitted.report.clone();
        map.insert("run".into(), self.run.clone().into());
        map.insert("model".into(), self.model.clone().into());
        map.serialize(s)
    }
}

/// The methods a program offers, by name.
#[derive(Clone, Default)]
pub struct Methods(Vec<Arc<dyn Method>>);

impl fmt::Debug for Methods {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.names()).finish()
    }
}

impl Methods {
    /// No method: a scenario with an `[[identification]]` is refused.
    pub fn none() -> Self {
        Self::default()
    }

    /// These and `method`.
    pub fn with(mut self, method: impl Method + 'static) -> Self {
        self.0.push(Arc::new(method));
        self
    }

    /// The names, in the order added.
    pub fn names(&self) -> Vec<&'static str> {
        self.0.iter().map(|m| m.name()).collect()
    }

    /// The spec's method.
    pub fn get(&self, spec: &IdentificationSpec) -> Result<&dyn Method> {
        self.0
            .iter()
            .find(|m| m.name() == spec.model)
            .map(|m| m.as_ref())
            .ok_or_else(|| Error::Invalid {
                context: format!("{}: model", spec.context()),
                message: if self.0.is_empty() {
                    format!(
                        "unknown model {:?}: this program offers no identification method",
                        spec.model
                    )
                } else {
                    format!(
                        "unknown model {:?} (one of {})",
                        spec.model,
                        self.names().join(", ")
                    )
                },
            })
    }

    /// Resolves a spec: its method, the method's keys and the generic ones (`assign`
    /// targets `"instance.variable"`, each a quantity of the method).
    pub fn configure(&self, spec: &IdentificationSpec) -> Result<Box<dyn Fit>> {
        let method = self.get(spec)?;
        let fit = method.configure(spec)?;
        for (target, q) in &spec.assign {
            if !method.quantities().contains(&q.as_str()) {
                return Err(Error::Invalid {
                    context: spec.context(),
                    message: format!(
                        "assign {target:?} = {q:?}: unknown quantity (one of {})",
                        method.quantities().join(", ")
                    ),
                });
            }
            if !target.contains('.') {
                return Err(Error::Invalid {
                    context: spec.context(),
                    message: format!("assign {target:?}: the target must be \"instance.variable\""),
                });
            }
        }
        Ok(fit)
    }

    /// Resolves `spec` and fits it on `rows`, the rows of `spec.run`.
    pub fn identify<'a>(
        &self,
        spec: &IdentificationSpec,
        rows: impl Into<Source<'a>>,
    ) -> Result<Identified> {
        let fitted = self.configure(spec)?.fit(rows.into())?;
        Ok(Identified {
            run: spec.run.clone(),
            model: spec.model.clone(),
            fitted,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A method whose fit is the mean of one column.
    struct Mean;

    struct MeanFit(String);

    impl Method for Mean {
        fn name(&self) -> &'static str {
            "mean"
        }
        fn quantities(&self) -> &'static [&'static str] {
            &["mean"]
        }
        fn configure(&self, spec: &IdentificationSpec) -> Result<Box<dyn Fit>> {
            let column = spec
                .options
                .get("column")
                .and_then(toml::Value::as_str)
                .ok_or_else(|| Error::Invalid {
                    context: spec.context(),
                    message: "needs column".into(),
                })?;
            Ok(Box::new(MeanFit(column.to_owned())))
        }
    }

    impl Fit for MeanFit {
        fn columns(&self) -> Vec<String> {
            vec![self.0.clone()]
        }
        fn fit(&self, rows: Source<'_>) -> Result<Fitted> {
            let (_, data) = crate::metrics::read_columns(rows, &[self.0.as_str()])?;
            let mean = data[0].iter().sum::<f64>() / data[0].len() as f64;
            Ok(Fitted {
                quantities: [("mean".to_owned(), mean)].into(),
                report: [("mean".to_owned(), mean.into())].into_iter().collect(),
                note: format!("mean {mean}"),
                summary: format!(": mean {mean}\n"),
            })
        }
    }

    fn spec(text: &str) -> IdentificationSpec {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn the_method_keys_reach_the_method_and_the_stage_checks_assign() {
        let methods = Methods::none().with(Mean);
        let s = spec("name = \"a\"\nrun = \"r\"\nmodel = \"mean\"\ncolumn = \"x\"\nassign = { \"p.k\" = \"mean\" }");
        assert_eq!(methods.configure(&s).unwrap().columns(), ["x"]);
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("r.csv");
        std::fs::write(&csv, "time,x\n0,1\n1,3\n").unwrap();
        let id = methods.identify(&s, &csv).unwrap();
        assert_eq!(id.quantity("mean"), Some(2.0));
        let json = serde_json::to_value(&id).unwrap();
        assert_eq!(json["run"], "r");
        assert_eq!(json["model"], "mean");
        assert_eq!(json["mean"], 2.0);

        let bad = spec("name = \"a\"\nrun = \"r\"\nmodel = \"mean\"\ncolumn = \"x\"\nassign = { \"p.k\" = \"median\" }");
        let e = methods.configure(&bad).err().unwrap().to_string();
        assert!(
            e.contains("unknown quantity") && e.contains("(one of mean)"),
            "{e}"
        );
        let bad = spec("name = \"a\"\nrun = \"r\"\nmodel = \"mean\"\ncolumn = \"x\"\nassign = { k = \"mean\" }");
        let e = methods.configure(&bad).err().unwrap().to_string();
        assert!(e.contains("\"instance.variable\""), "{e}");
    }

    #[test]
    fn an_unknown_model_names_the_methods_offered() {
        let s = spec("name = \"a\"\nrun = \"r\"\nmodel = \"spline\"");
        let e = Methods::none()
            .with(Mean)
            .configure(&s)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("unknown model \"spline\" (one of mean)"), "{e}");
        let e = Methods::none().configure(&s).err().unwrap().to_string();
        assert!(e.contains("offers no identification method"), "{e}");
    }
}
