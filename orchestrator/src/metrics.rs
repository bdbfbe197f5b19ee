//! Metrics computed from a run's CSV after the run (so they describe exactly what was
//! recorded). Definitions, for samples (t_i, s_i, r_i) of a signal s and reference r:
//!
//! - `rms_error`: sqrt(mean((s_i - r_i)^2)).
//! - `max_abs_error`: max |s_i - r_i|.
//! - `settle_time`: the settling time t_s, the earliest sample time such that
//!   |s_i - r_i| <= band for every sample with t_i >= t_s up to the end of the run.
//!   If the last sample is outside the band the signal never settles (`null`).
//! - `nrmse`: RMS(r_i - s_i) / RMS(r_i) (s is the estimate, r the true value).
//! - `rel_err_percentile`: the p-th percentile (linear interpolation between order
//!   statistics) of |(r_i - s_i) / r_i| over the samples where |r_i| >= min_fraction
//!   times max |r| (the ratio is meaningless near the zero crossings of r).
//! - `rms`, `max_abs`, `final`: of s alone.
//!
//! `after` restricts the samples to t_i >= a time, or to t_i >= the value of a
//! `settle_time` metric of the same run (computed first, whatever the order).

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::scenario::{After, MetricKind, MetricSpec};

/// Reads the `time` column and the named columns of a CSV written by the recorder.
pub fn read_columns(csv_path: &Path, names: &[&str]) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let bad = |message: String| Error::Invalid {
        context: csv_path.display().to_string(),
        message,
    };
    let mut rd = csv::Reader::from_path(csv_path).map_err(|e| bad(e.to_string()))?;
    let headers = rd.headers().map_err(|e| bad(e.to_string()))?.clone();
    let idx = |n: &str| {
        headers
            .iter()
            .position(|h| h == n)
            .ok_or_else(|| bad(format!("no column {n:?}")))
    };
    let t_idx = idx("time")?;
    let cols: Vec<usize> = names.iter().map(|n| idx(n)).collect::<Result<_>>()?;
    let mut time = Vec::new();
    let mut data = vec![Vec::new(); cols.len()];
    for rec in rd.records() {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let num = |i: usize| -> Result<f64> {
            let s = rec.get(i).unwrap_or("");
            s.parse::<f64>()
                .map_err(|_| bad(format!("value {s:?} is not a number")))
        };
        time.push(num(t_idx)?);
        for (d, &c) in data.iter_mut().zip(&cols) {
            d.push(num(c)?);
        }
    }
    Ok((time, data))
}

/// p-th percentile (0..=100) with linear interpolation; None for no samples.
pub fn percentile(values: &mut [f64], p: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let pos = (p / 100.0).clamp(0.0, 1.0) * (values.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    Some(values[lo] + (pos - lo as f64) * (values[hi] - values[lo]))
}

/// Settling time: earliest t such that |e| <= band from there to the end.
pub fn settle_time(
    time: &[f64],
    err: impl DoubleEndedIterator<Item = f64> + ExactSizeIterator,
    band: f64,
) -> Option<f64> {
    let n = err.len();
    let mut first_inside = None;
    for (i, e) in err.enumerate().rev() {
        if e.abs() <= band {
            first_inside = Some(i);
        } else {
            break;
        }
    }
    // Never left the band from the start, or settled at some sample; None if the last
    // sample is outside.
    first_inside.filter(|_| n > 0).map(|i| time[i])
}

/// Computes a run's metrics from its CSV. Values are `None` when undefined (no
/// settling, no samples in the window).
pub fn compute(csv_path: &Path, specs: &[MetricSpec]) -> Result<BTreeMap<String, Option<f64>>> {
    if specs.is_empty() {
        return Ok(BTreeMap::new());
    }
    let mut names: Vec<&str> = Vec::new();
    for m in specs {
        for s in std::iter::once(&m.signal).chain(m.reference.iter()) {
            if !names.contains(&s.as_str()) {
                names.push(s);
            }
        }
    }
    let (time, data) = read_columns(csv_path, &names)?;
    let col = |n: &str| &data[names.iter().position(|x| *x == n).expect("collected above")];
    let mut out = BTreeMap::new();
    let invalid = |m: &MetricSpec, message: String| Error::Invalid {
        context: format!("metric {:?}", m.name),
        message,
    };
    // Settling times first: others may start at them.
    let order: Vec<&MetricSpec> = specs
        .iter()
        .filter(|m| m.kind == MetricKind::SettleTime)
        .chain(specs.iter().filter(|m| m.kind != MetricKind::SettleTime))
        .collect();
    for m in order {
        let s = col(&m.signal);
        let r = m.reference.as_deref().map(col);
        let need_ref =
            || r.ok_or_else(|| invalid(m, format!("kind {:?} needs a reference", m.kind)));
        let t_from = match &m.after {
            None => f64::NEG_INFINITY,
            Some(After::Time(t)) => *t,
            Some(After::Metric(name)) => match out.get(name) {
                Some(Some(t)) => *t,
                Some(None) => {
                    // Never settled: nothing after it.
                    out.insert(m.name.clone(), None);
                    continue;
                }
                None => {
                    return Err(invalid(
                        m,
                        format!("after = {name:?} is not a settle_time metric of this run"),
                    ))
                }
            },
        };
        let win: Vec<usize> = (0..time.len()).filter(|&i| time[i] >= t_from).collect();
        let rms = |f: &dyn Fn(usize) -> f64| -> Option<f64> {
            (!win.is_empty())
                .then(|| (win.iter().map(|&i| f(i).powi(2)).sum::<f64>() / win.len() as f64).sqrt())
        };
        let value = match m.kind {
            MetricKind::RmsError => {
                let r = need_ref()?;
                rms(&|i| s[i] - r[i])
            }
            MetricKind::MaxAbsError => {
                let r = need_ref()?;
                win.iter().map(|&i| (s[i] - r[i]).abs()).reduce(f64::max)
            }
            MetricKind::SettleTime => {
                let r = need_ref()?;
                let band = m
                    .band
                    .ok_or_else(|| invalid(m, "settle_time needs band".into()))?;
                let ts: Vec<f64> = win.iter().map(|&i| time[i]).collect();
                settle_time(
                    &ts,
                    win.iter()
                        .map(|&i| s[i] - r[i])
                        .collect::<Vec<_>>()
                        .into_iter(),
                    band,
                )
            }
            MetricKind::Nrmse => {
                let r = need_ref()?;
                match (rms(&|i| r[i] - s[i]), rms(&|i| r[i])) {
                    (Some(a), Some(b)) if b > 0.0 => Some(a / b),
                    _ => None,
                }
            }
            MetricKind::RelErrPercentile => {
                let r = need_ref()?;
                let p = m
                    .percentile
                    .ok_or_else(|| invalid(m, "rel_err_percentile needs percentile".into()))?;
                let frac = m.min_fraction.unwrap_or(0.1);
                let max = win.iter().map(|&i| r[i].abs()).fold(0.0, f64::max);
                let mut rel: Vec<f64> = win
                    .iter()
                    .filter(|&&i| r[i].abs() >= frac * max && r[i] != 0.0)
                    .map(|&i| ((r[i] - s[i]) / r[i]).abs())
                    .collect();
                percentile(&mut rel, p)
            }
            MetricKind::Rms => rms(&|i| s[i]),
            MetricKind::MaxAbs => win.iter().map(|&i| s[i].abs()).reduce(f64::max),
            MetricKind::Final => win.last().map(|&i| s[i]),
        };
        out.insert(m.name.clone(), value.filter(|v| v.is_finite()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settle_time_is_the_last_entry_into_the_band() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let e = [5.0, 0.1, 2.0, 0.1, 0.05];
        assert_eq!(settle_time(&t, e.into_iter(), 0.5), Some(3.0));
        assert_eq!(settle_time(&t, [0.0; 5].into_iter(), 0.5), Some(0.0));
        assert_eq!(
            settle_time(&t, [0.0, 0.0, 0.0, 0.0, 1.0].into_iter(), 0.5),
            None
        );
    }

    #[test]
    fn percentiles_interpolate() {
        let mut v = vec![4.0, 1.0, 3.0, 2.0];
        assert_eq!(percentile(&mut v, 50.0), Some(2.5));
        assert_eq!(percentile(&mut v, 100.0), Some(4.0));
        assert_eq!(percentile(&mut [], 50.0), None);
    }
}
