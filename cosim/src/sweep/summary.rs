//! The population summary of a sweep: per metric, over the cases where it is defined,
//! min, 5th, 50th and 95th percentiles (linear interpolation,
//! [`crate::metrics::percentile`]), max, and the worst cases (largest values) with
//! their parameters; written as `summary.json` and `summary.txt`.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::spec::Sweep;
use super::table::Record;
use crate::error::Result;

/// The `k` records with the largest finite value of metric `m`, largest first (ties
/// by index).
pub fn worst(rows: &[Record], m: usize, k: usize) -> Vec<&Record> {
    let mut v: Vec<(&Record, f64)> = rows
        .iter()
        .filter_map(|r| r.metrics[m].filter(|x| x.is_finite()).map(|x| (r, x)))
        .collect();
    v.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.index.cmp(&b.0.index)));
    v.into_iter().take(k).map(|(r, _)| r).collect()
}

/// Six decimals in the usual range, else six significant digits in e-notation.
fn short(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        format!("{x:.6}")
    } else {
        format!("{x:.5e}")
    }
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => short(*x),
        other => other.to_string(),
    }
}

/// Writes `summary.json` and `summary.txt` into `out`; returns the text.
pub fn write(
    sweep: &Sweep,
    metrics: &[String],
    rows: &[Record],
    figures: &[PathBuf],
    out: &Path,
) -> Result<String> {
    let columns = sweep.columns();
    let failed: Vec<&Record> = rows.iter().filter(|r| r.error.is_some()).collect();
    let mut text = format!(
        "\nsweep {} ({} cases, {} failed)\n",
        sweep.name,
        rows.len(),
        failed.len()
    );
    text += &format!(
        "  {:<44} {:>6} {:>12} {:>12} {:>12} {:>12} {:>12}\n",
        "metric", "n", "min", "p5", "p50", "p95", "max"
    );
    let mut per_metric = serde_json::Map::new();
    let mut worst_text = String::new();
    for (m, name) in metrics.iter().enumerate() {
        let mut v: Vec<f64> = rows
            .iter()
            .filter_map(|r| r.metrics[m].filter(|x| x.is_finite()))
            .collect();
        let n = v.len();
        let p = |v: &mut Vec<f64>, q: f64| crate::metrics::percentile(v, q);
        let stats = [0.0, 5.0, 50.0, 95.0, 100.0].map(|q| p(&mut v, q));
        let cell = |x: Option<f64>| x.map_or("-".to_owned(), short);
        text += &format!(
            "  {:<44} {:>6} {:>12} {:>12} {:>12} {:>12} {:>12}\n",
            name,
            n,
            cell(stats[0]),
            cell(stats[1]),
            cell(stats[2]),
            cell(stats[3]),
            cell(stats[4])
        );
        let worst_rows = worst(rows, m, sweep.worst);
        if !worst_rows.is_empty() {
            worst_text += &format!("\n  largest {name}:\n");
        }
        let mut worst_json = Vec::new();
        for r in worst_rows {
            let case = &sweep.cases[r.index as usize];
            let params: Vec<String> = columns
                .iter()
                .zip(&case.values)
                .map(|(c, v)| format!("{c} = {}", value_text(v)))
                .collect();
            worst_text += &format!(
                "    case {:>6}: {}  ({})\n",
                r.index,
                short(r.metrics[m].unwrap_or(f64::NAN)),
                params.join(", ")
            );
            let pj: serde_json::Map<String, Value> = columns
                .iter()
                .zip(&case.values)
                .map(|(c, v)| {
                    (
                        (*c).to_owned(),
                        serde_json::to_value(v).unwrap_or(Value::Null),
                    )
                })
                .collect();
            worst_json.push(json!({"index": r.index, "value": r.metrics[m], "parameters": pj}));
        }
        per_metric.insert(
            name.clone(),
            json!({
                "n": n, "min": stats[0], "p5": stats[1], "p50": stats[2], "p95": stats[3],
                "max": stats[4], "worst": worst_json,
            }),
        );
    }
    text += &worst_text;
    if !failed.is_empty() {
        text += &format!("\n  failed cases ({}; the first 10):\n", failed.len());
        for r in failed.iter().take(10) {
            text += &format!(
                "    case {:>6}: {}\n",
                r.index,
                crate::error::shorten(r.error.as_deref().unwrap_or_default())
            );
        }
    }
    let doc = json!({
        "sweep": sweep.name,
        "file": sweep.file.display().to_string(),
        "cases": rows.len(),
        "failed": failed.len(),
        "metrics": per_metric,
        "failures": failed.iter().take(100).map(|r| json!({"index": r.index, "error": r.error})).collect::<Vec<_>>(),
        "figures": figures.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
    });
    let pretty = serde_json::to_string_pretty(&doc).expect("plain values") + "\n";
    crate::output::write_atomically(&out.join("summary.json"), pretty.as_bytes())?;
    crate::output::write_atomically(&out.join("summary.txt"), text.as_bytes())?;
    Ok(text)
}
