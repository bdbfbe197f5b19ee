//! Metrics computed from a run's CSV after the run (so they describe exactly what was
//! recorded). Definitions, for samples (t_i, s_i, r_i) of a signal s and reference r:
//!
//! - `rms_error`: sqrt(mean((s_i - r_i)^2)).
//! - `max_abs_error`: max |s_i - r_i|.
//! - `settle_time`: the settling time t_s, the earliest sample time such that
//!   |s_i - r_i| <= band for every sample with t_i >= t_s up to the end of the run.
//!   If the last sample is outside the band the signal never settles (`null`). The
//!   band is given (`band`) or a fraction of max |r| (`band_fraction`); with
//!   `outside_jumps = true` the samples in the windows after jumps of r (below) do
//!   not count: the settling of an estimate, not its lag behind steps.
//! - `nrmse`: RMS(r_i - s_i) / RMS(r_i) (s is the estimate, r the true value).
//! - `rel_err_percentile`: the p-th percentile (linear interpolation between order
//!   statistics) of |(r_i - s_i) / r_i| over the samples where |r_i| >= min_fraction
//!   times max |r| (the ratio is meaningless near the zero crossings of r).
//! - `rms`, `max_abs`, `final`: of s alone.
//! - `jump_count`: the number of jumps of r, samples i with |r_i - r_i-1| >
//!   `jump_threshold` (default 1, in r's unit: for a torque recorded every
//!   millisecond, a step of more than 1 N·m within one communication step).
//! - `nrmse_outside_jumps`: `nrmse` over the samples outside [t_i, t_i + `jump_window`]
//!   (default 0.3 s) of every jump i. An estimator that sees only the motion cannot
//!   follow a step of the true value before its effect shows; this measures it
//!   everywhere else.
//! - `abs_share`: sum |s_i| / (sum |s_i| + sum |r_i|), the share of s in the total
//!   of two torques on a uniform time grid: integral |s| / (integral |s| + integral |r|)
//!   by the rectangle rule (`human_effort_share` with s = tau_h, r = tau_robot).
//!
//! `after` restricts the samples to t_i >= a time, or to t_i >= the value of a
//! `settle_time` metric of the same run (computed first, whatever the order), or to
//! the latest of a list of those (`after = ["settle_time_s", 0.5]`).
//!
//! The CSV is read row by row, in passes, never whole: the memory a run's metrics take
//! does not grow with its length. A metric whose window starts at a settling time
//! waits for the pass that finds it; `band_fraction` and `min_fraction` need max |r|
//! over the window, one pass before; a percentile then needs two to six passes to find
//! its two order statistics exactly (see `select`). The paper scenario's assisted runs
//! take four passes over their CSV at 20 s (the settling time; the metrics after it and
//! max |r|; the percentiles' histogram; the values they keep), five at 1000 s (one
//! more histogram), counted with strace.

use std::collections::BTreeMap;

use crate::error::{Error, Result};
use crate::scenario::{After, MetricKind, MetricSpec};
use crate::table::Source;

mod rows;
mod select;
mod validate;

pub use rows::Rows;
pub use select::Percentile;
pub use validate::validate;

/// Reads the `time` column and the named columns of a run's rows, a CSV written by the
/// recorder or a table kept in memory (whole, for the figures and the identification;
/// the metrics stream them).
pub fn read_columns<'a>(
    source: impl Into<Source<'a>>,
    names: &[&str],
) -> Result<(Vec<f64>, Vec<Vec<f64>>)> {
    let mut rows = Rows::open(source, names)?;
    let mut time = Vec::new();
    let mut data = vec![Vec::new(); names.len()];
    let (mut t, mut row) = (0.0, vec![0.0; names.len()]);
    while rows.next_row(&mut t, &mut row)? {
        time.push(t);
        for (d, &v) in data.iter_mut().zip(&row) {
            d.push(v);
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

/// Indices i >= 1 where |r_i - r_i-1| > threshold.
pub fn jump_indices(r: &[f64], threshold: f64) -> Vec<usize> {
    (1..r.len())
        .filter(|&i| (r[i] - r[i - 1]).abs() > threshold)
        .collect()
}

/// The jumps of r (see [`jump_indices`]) and the windows [t_j, t_j + window] after
/// them, found sample by sample.
#[derive(Debug)]
struct Jumps {
    threshold: f64,
    window: f64,
    prev: Option<f64>,
    /// Ends of the windows still open. A window closes at the first sample past its
    /// end, so with increasing time at most the jumps of one window's length are here.
    open: Vec<f64>,
}

impl Jumps {
    fn new(threshold: f64, window: f64) -> Self {
        Self {
            threshold,
            window,
            prev: None,
            open: Vec::new(),
        }
    }

    /// The next sample: whether it is a jump, and whether it lies in a window.
    fn next(&mut self, t: f64, r: f64) -> (bool, bool) {
        let jump = self.prev.is_some_and(|p| (r - p).abs() > self.threshold);
        self.prev = Some(r);
        self.open.retain(|&end| t <= end);
        if jump {
            self.open.push(t + self.window);
        }
        (jump, !self.open.is_empty())
    }
}

/// Sums as `Iterator::sum` does (from -0.0, in order), so that the results are those
/// of the whole-column definitions to the last bit.
const SUM0: f64 = -0.0;

/// What one metric gathers during one pass.
#[derive(Debug)]
enum Acc {
    /// max |r| over the window (for band_fraction, min_fraction); then `then`.
    MaxRef { max: f64, then: AfterMax },
    /// Settling: the time the signal entered the band for the last time.
    Settle {
        band: f64,
        jumps: Option<Jumps>,
        since: Option<f64>,
    },
    /// sqrt(mean(x^2)) of s - r (`error`) or of s.
    Rms { error: bool, sum: f64, n: u64 },
    /// max |x| of s - r (`error`) or of s.
    MaxAbs { error: bool, max: Option<f64> },
    /// RMS(r - s) / RMS(r).
    Nrmse { num: f64, den: f64, n: u64 },
    /// `Nrmse` outside the jump windows.
    NrmseOutside {
        jumps: Jumps,
        num: f64,
        den: f64,
        kept: bool,
    },
    /// Jumps in the window.
    JumpCount { jumps: Jumps, count: u64 },
    /// s at the last sample.
    Final { last: Option<f64> },
    /// The percentile of |(r - s) / r| where |r| >= min (and r != 0).
    RelErr { min: f64, sel: Percentile },
    /// sum |s| and sum |r|, for sum |s| / (sum |s| + sum |r|).
    AbsShare { s_sum: f64, r_sum: f64 },
}

/// What max |r| is for.
#[derive(Debug)]
enum AfterMax {
    /// band = fraction * max |r|.
    Band { fraction: f64, jumps: Option<Jumps> },
    /// min = fraction * max |r|, for the p-th percentile.
    RelErr { fraction: f64, p: f64 },
}

impl Acc {
    /// A sample of the run (every one, in order); `inside`: whether it is in the
    /// metric's window.
    fn feed(&mut self, inside: bool, t: f64, s: f64, r: f64) {
        match self {
            Acc::MaxRef { max, .. } => {
                if inside {
                    *max = max.max(r.abs());
                }
            }
            Acc::Settle { band, jumps, since } => {
                let skip = jumps.as_mut().is_some_and(|j| j.next(t, r).1);
                if inside {
                    let e = if skip { 0.0 } else { s - r };
                    if e.abs() <= *band {
                        since.get_or_insert(t);
                    } else {
                        *since = None;
                    }
                }
            }
            Acc::Rms { error, sum, n } => {
                if inside {
                    let x = if *error { s - r } else { s };
                    *sum += x.powi(2);
                    *n += 1;
                }
            }
            Acc::MaxAbs { error, max } => {
                if inside {
                    let x = if *error { (s - r).abs() } else { s.abs() };
                    *max = Some(max.map_or(x, |m| m.max(x)));
                }
            }
            Acc::Nrmse { num, den, n } => {
                if inside {
                    *num += (r - s).powi(2);
                    *den += r.powi(2);
                    *n += 1;
                }
            }
            Acc::NrmseOutside {
                jumps,
                num,
                den,
                kept,
            } => {
                let skip = jumps.next(t, r).1;
                if inside && !skip {
                    *num += (r - s).powi(2);
                    *den += r.powi(2);
                    *kept = true;
                }
            }
            Acc::JumpCount { jumps, count } => {
                if jumps.next(t, r).0 && inside {
                    *count += 1;
                }
            }
            Acc::Final { last } => {
                if inside {
                    *last = Some(s);
                }
            }
            Acc::RelErr { min, sel } => {
                if inside && r.abs() >= *min && r != 0.0 {
                    sel.push(((r - s) / r).abs());
                }
            }
            Acc::AbsShare { s_sum, r_sum } => {
                if inside {
                    *s_sum += s.abs();
                    *r_sum += r.abs();
                }
            }
        }
    }

    /// Ends a pass: the value, or what the next pass gathers.
    fn end(self) -> Ended {
        let rms = |sum: f64, n: u64| (n > 0).then(|| (sum / n as f64).sqrt());
        match self {
            Acc::MaxRef { max, then } => Ended::Next(match then {
                AfterMax::Band { fraction, jumps } => Acc::Settle {
                    band: fraction * max,
                    jumps,
                    since: None,
                },
                AfterMax::RelErr { fraction, p } => Acc::RelErr {
                    min: fraction * max,
                    sel: Percentile::new(p),
                },
            }),
            Acc::Settle { since, .. } => Ended::Value(since),
            Acc::Rms { sum, n, .. } => Ended::Value(rms(sum, n)),
            Acc::MaxAbs { max, .. } => Ended::Value(max),
            Acc::Nrmse { num, den, n } => Ended::Value(match (rms(num, n), rms(den, n)) {
                (Some(a), Some(b)) if b > 0.0 => Some(a / b),
                _ => None,
            }),
            Acc::NrmseOutside { num, den, kept, .. } => {
                Ended::Value((kept && den > 0.0).then(|| (num / den).sqrt()))
            }
            Acc::JumpCount { count, .. } => Ended::Value(Some(count as f64)),
            Acc::Final { last } => Ended::Value(last),
            Acc::AbsShare { s_sum, r_sum } => {
                Ended::Value((s_sum + r_sum > 0.0).then(|| s_sum / (s_sum + r_sum)))
            }
            Acc::RelErr { min, mut sel } => match sel.end_pass() {
                Ok(true) => Ended::Value(sel.result().flatten()),
                Ok(false) => Ended::Next(Acc::RelErr { min, sel }),
                Err(select::Changed) => Ended::Changed,
            },
        }
    }
}

/// What a pass ended with.
#[derive(Debug)]
enum Ended {
    /// The metric's value.
    Value(Option<f64>),
    /// It needs another pass, gathering this.
    Next(Acc),
    /// This pass read other values than the one before: the CSV changed meanwhile.
    Changed,
}

/// The start time an `after` gives: a time, a settle_time metric computed already
/// (`None` if it never settled), or the latest of several; `Err(None)` while a
/// settling time it needs is not known yet.
fn start_of(
    after: &After,
    done: &BTreeMap<String, Option<f64>>,
    allowed: &dyn Fn(&str) -> bool,
) -> std::result::Result<Option<f64>, Option<String>> {
    match after {
        After::Time(t) => Ok(Some(*t)),
        After::Metric(name) if !allowed(name) => Err(Some(format!(
            "after = {name:?} is not a settle_time metric of this run"
        ))),
        After::Metric(name) => done.get(name).copied().ok_or(None),
        After::Latest(list) => {
            let mut t = f64::NEG_INFINITY;
            for a in list {
                match start_of(a, done, allowed)? {
                    Some(x) => t = t.max(x),
                    None => return Ok(None),
                }
            }
            Ok(Some(t))
        }
    }
}

fn jump_window(m: &MetricSpec) -> Result<f64> {
    let w = m.jump_window.unwrap_or(0.3);
    if w.is_finite() && w >= 0.0 {
        Ok(w)
    } else {
        Err(Error::Invalid {
            context: format!("metric {:?}", m.name),
            message: format!("jump_window = {w} must be finite and >= 0"),
        })
    }
}

fn jump_threshold(m: &MetricSpec) -> Result<f64> {
    let thr = m.jump_threshold.unwrap_or(1.0);
    if thr.is_finite() && thr > 0.0 {
        Ok(thr)
    } else {
        Err(Error::Invalid {
            context: format!("metric {:?}", m.name),
            message: format!("jump_threshold = {thr} must be positive and finite"),
        })
    }
}

/// What metric `m` gathers in its first pass (`has_ref`: it has a reference column).
fn first_pass(m: &MetricSpec, has_ref: bool) -> Result<Acc> {
    let invalid = |message: String| Error::Invalid {
        context: format!("metric {:?}", m.name),
        message,
    };
    if !has_ref
        && !matches!(
            m.kind,
            MetricKind::Rms | MetricKind::MaxAbs | MetricKind::Final
        )
    {
        return Err(invalid(format!("kind {:?} needs a reference", m.kind)));
    }
    let jumps = || Ok::<_, Error>(Jumps::new(jump_threshold(m)?, jump_window(m)?));
    Ok(match m.kind {
        MetricKind::RmsError => Acc::Rms {
            error: true,
            sum: SUM0,
            n: 0,
        },
        MetricKind::MaxAbsError => Acc::MaxAbs {
            error: true,
            max: None,
        },
        MetricKind::SettleTime => {
            let jumps = if m.outside_jumps.unwrap_or(false) {
                Some(jumps()?)
            } else {
                None
            };
            match (m.band, m.band_fraction) {
                (Some(band), None) => Acc::Settle {
                    band,
                    jumps,
                    since: None,
                },
                (None, Some(fraction)) => Acc::MaxRef {
                    max: 0.0,
                    then: AfterMax::Band { fraction, jumps },
                },
                _ => {
                    return Err(invalid(
                        "settle_time needs exactly one of band, band_fraction".into(),
                    ))
                }
            }
        }
        MetricKind::Nrmse => Acc::Nrmse {
            num: SUM0,
            den: SUM0,
            n: 0,
        },
        MetricKind::RelErrPercentile => Acc::MaxRef {
            max: 0.0,
            then: AfterMax::RelErr {
                fraction: m.min_fraction.unwrap_or(0.1),
                p: m.percentile
                    .ok_or_else(|| invalid("rel_err_percentile needs percentile".into()))?,
            },
        },
        MetricKind::JumpCount => Acc::JumpCount {
            jumps: jumps()?,
            count: 0,
        },
        MetricKind::NrmseOutsideJumps => Acc::NrmseOutside {
            jumps: jumps()?,
            num: SUM0,
            den: SUM0,
            kept: false,
        },
        MetricKind::Rms => Acc::Rms {
            error: false,
            sum: SUM0,
            n: 0,
        },
        MetricKind::MaxAbs => Acc::MaxAbs {
            error: false,
            max: None,
        },
        MetricKind::Final => Acc::Final { last: None },
        MetricKind::AbsShare => Acc::AbsShare {
            s_sum: SUM0,
            r_sum: SUM0,
        },
    })
}

/// A metric being computed: its window's start and columns, and this pass's state.
struct Running {
    spec: usize,
    from: f64,
    s: usize,
    r: Option<usize>,
    acc: Acc,
}

/// Computes a run's metrics from its rows (its CSV or its table), reading them in
/// passes row by row (memory independent of the run's length). Values are `None` when
/// undefined (no settling, no samples in the window).
pub fn compute<'a>(
    source: impl Into<Source<'a>>,
    specs: &[MetricSpec],
) -> Result<BTreeMap<String, Option<f64>>> {
    let source = source.into();
    if specs.is_empty() {
        return Ok(BTreeMap::new());
    }
    let mut names: Vec<&str> = Vec::new();
    for m in specs {
        for s in m.columns() {
            if !names.contains(&s.as_str()) {
                names.push(s);
            }
        }
    }
    let col = |n: &str| names.iter().position(|x| *x == n).expect("collected above");
    // Settling times first: others may start at them. A settle_time metric may start
    // at the settling time of one before it in this order, any other metric at any.
    let order: Vec<usize> = (0..specs.len())
        .filter(|&k| specs[k].kind == MetricKind::SettleTime)
        .chain((0..specs.len()).filter(|&k| specs[k].kind != MetricKind::SettleTime))
        .collect();
    let mut out: BTreeMap<String, Option<f64>> = BTreeMap::new();
    let mut waiting: Vec<usize> = order.clone();
    let mut running: Vec<Running> = Vec::new();
    let mut values = vec![0.0; names.len()];
    loop {
        // Every metric whose window is known now starts.
        let mut still = Vec::new();
        for &k in &waiting {
            let m = &specs[k];
            let pos = order.iter().position(|&o| o == k).expect("in the order");
            let allowed = |name: &str| {
                order[..if m.kind == MetricKind::SettleTime {
                    pos
                } else {
                    order.len()
                }]
                    .iter()
                    .any(|&o| specs[o].name == name && specs[o].kind == MetricKind::SettleTime)
            };
            let from = match &m.after {
                None => Some(f64::NEG_INFINITY),
                Some(after) => match start_of(after, &out, &allowed) {
                    Ok(from) => from,
                    Err(None) => {
                        still.push(k);
                        continue;
                    }
                    Err(Some(message)) => {
                        return Err(Error::Invalid {
                            context: format!("metric {:?}", m.name),
                            message,
                        })
                    }
                },
            };
            match from {
                // Never settled: nothing after it.
                None => {
                    out.insert(m.name.clone(), None);
                }
                Some(from) => running.push(Running {
                    spec: k,
                    from,
                    s: col(&m.signal),
                    r: m.reference.as_deref().map(col),
                    acc: first_pass(m, m.reference.is_some())?,
                }),
            }
        }
        waiting = still;
        if running.is_empty() {
            break;
        }
        let mut rows = Rows::open(source, &names)?;
        let mut t = 0.0;
        while rows.next_row(&mut t, &mut values)? {
            for m in &mut running {
                let r = m.r.map_or(f64::NAN, |r| values[r]);
                m.acc.feed(t >= m.from, t, values[m.s], r);
            }
        }
        for m in std::mem::take(&mut running) {
            match m.acc.end() {
                Ended::Value(v) => {
                    out.insert(specs[m.spec].name.clone(), v.filter(|v| v.is_finite()));
                }
                Ended::Next(acc) => running.push(Running { acc, ..m }),
                Ended::Changed => {
                    return Err(Error::Invalid {
                        context: source.to_string(),
                        message: "changed while its metrics were computed".into(),
                    })
                }
            }
        }
    }
    debug_assert!(waiting.is_empty(), "every settling time was computed");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn abs_share_is_the_signal_share_of_the_two_absolute_sums() {
        // |s| = 1 everywhere, |r| = 3 everywhere (signs alternate): share 1 / 4; from
        // t = 0.5 on r is 0: share 1.
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("x.csv");
        let mut text = String::from("time,s,r\n");
        for k in 0..100 {
            let t = k as f64 * 0.01;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let r = if k < 50 { -3.0 * sign } else { 0.0 };
            text.push_str(&format!("{t},{},{r}\n", sign));
        }
        std::fs::write(&csv, text).unwrap();
        let all = MetricSpec {
            name: "all".into(),
            ..spec(MetricKind::AbsShare)
        };
        let late = MetricSpec {
            name: "late".into(),
            after: Some(After::Time(0.5)),
            ..spec(MetricKind::AbsShare)
        };
        let out = compute(&csv, &[all, late]).unwrap();
        let share = out["all"].unwrap();
        assert!((share - 100.0 / (100.0 + 150.0)).abs() < 1e-12, "{share}");
        assert_eq!(out["late"], Some(1.0));
    }

    #[test]
    fn settle_time_is_the_last_entry_into_the_band() {
        let settle = |e: [f64; 5]| {
            let mut acc = Acc::Settle {
                band: 0.5,
                jumps: None,
                since: None,
            };
            for (k, e) in e.into_iter().enumerate() {
                acc.feed(true, k as f64, e, 0.0);
            }
            match acc.end() {
                Ended::Value(v) => v,
                other => panic!("{other:?}"),
            }
        };
        assert_eq!(settle([5.0, 0.1, 2.0, 0.1, 0.05]), Some(3.0));
        assert_eq!(settle([0.0; 5]), Some(0.0));
        assert_eq!(settle([0.0, 0.0, 0.0, 0.0, 1.0]), None);
    }

    fn spec(kind: MetricKind) -> MetricSpec {
        MetricSpec {
            name: "m".into(),
            kind,
            signal: "s".into(),
            reference: Some("r".into()),
            after: None,
            band: None,
            percentile: None,
            min_fraction: None,
            jump_threshold: Some(1.0),
            jump_window: Some(0.305),
            band_fraction: None,
            outside_jumps: None,
        }
    }

    #[test]
    fn nrmse_outside_jumps_leaves_out_the_window_after_each_jump() {
        // r steps from 1 to 3 at t = 1.0 and back to 1 at t = 2.0; s follows r one
        // sample late (error 2 at the jump samples) and is off by 0.01 elsewhere.
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("x.csv");
        let mut text = String::from("time,s,r\n");
        for k in 0..300 {
            let t = k as f64 * 0.01;
            let r = if (1.0..2.0).contains(&(t + 1e-9)) {
                3.0
            } else {
                1.0
            };
            let late = if k == 100 {
                1.0
            } else if k == 200 {
                3.0
            } else {
                r
            };
            text += &format!("{t},{},{r}\n", late + 0.01);
        }
        std::fs::write(&csv, text).unwrap();
        let out = compute(
            &csv,
            &[
                MetricSpec {
                    name: "outside".into(),
                    ..spec(MetricKind::NrmseOutsideJumps)
                },
                MetricSpec {
                    name: "jumps".into(),
                    ..spec(MetricKind::JumpCount)
                },
                MetricSpec {
                    name: "all".into(),
                    ..spec(MetricKind::Nrmse)
                },
            ],
        )
        .unwrap();
        assert_eq!(out["jumps"], Some(2.0));
        // Outside the windows (0.305 s, so no sample sits on a window's edge) the
        // error is exactly 0.01: NRMSE = 0.01 / RMS(r over the kept samples).
        let kept: Vec<f64> = (0..300)
            .map(|k| k as f64 * 0.01)
            .filter(|t| !((1.0 - 1e-9..=1.305).contains(t) || (2.0 - 1e-9..=2.305).contains(t)))
            .map(|t| {
                if (1.0..2.0).contains(&(t + 1e-9)) {
                    3.0
                } else {
                    1.0
                }
            })
            .collect();
        let rms_r = (kept.iter().map(|r| r * r).sum::<f64>() / kept.len() as f64).sqrt();
        let got = out["outside"].unwrap();
        assert!(
            (got - 0.01 / rms_r).abs() < 1e-9,
            "{got} vs {}",
            0.01 / rms_r
        );
        // The full NRMSE includes the two late samples and is much larger.
        assert!(out["all"].unwrap() > 10.0 * got);
    }

    #[test]
    fn estimate_settling_ignores_jump_windows_and_after_takes_the_latest() {
        // e = 1 until t = 0.5, then 0.01; r = 2 with a jump to 4 at t = 1.5 where the
        // estimate lags by 2 for 0.1 s.
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("x.csv");
        let mut text = String::from("time,s,r\n");
        for k in 0..300 {
            let t = k as f64 * 0.01;
            let r = if t < 1.5 - 1e-9 { 2.0 } else { 4.0 };
            let mut e = if t < 0.5 - 1e-9 { 1.0 } else { 0.01 };
            if (1.5 - 1e-9..1.6 - 1e-9).contains(&t) {
                e = 2.0;
            }
            text += &format!("{t},{},{r}\n", r - e);
        }
        std::fs::write(&csv, text).unwrap();
        let settle = |name: &str, outside_jumps| MetricSpec {
            name: name.into(),
            band: None,
            band_fraction: Some(0.02),
            outside_jumps: Some(outside_jumps),
            ..spec(MetricKind::SettleTime)
        };
        let out = compute(
            &csv,
            &[
                settle("skip", true),
                settle("all", false),
                MetricSpec {
                    name: "late".into(),
                    after: Some(After::Latest(vec![
                        After::Metric("skip".into()),
                        After::Time(1.0),
                    ])),
                    ..spec(MetricKind::Nrmse)
                },
            ],
        )
        .unwrap();
        // Band 2 % of max |r| = 0.08: the estimate is inside from t = 0.5 on, except in
        // the jump's window, which only the first metric leaves out.
        assert!((out["skip"].unwrap() - 0.5).abs() < 1e-9, "{out:?}");
        assert!((out["all"].unwrap() - 1.6).abs() < 1e-9, "{out:?}");
        // From max(0.5, 1.0) = 1.0 on, including the lag: NRMSE > 0.01 / 4.
        assert!(out["late"].unwrap() > 0.1, "{out:?}");
    }

    #[test]
    fn percentiles_interpolate() {
        let mut v = vec![4.0, 1.0, 3.0, 2.0];
        assert_eq!(percentile(&mut v, 50.0), Some(2.5));
        assert_eq!(percentile(&mut v, 100.0), Some(4.0));
        assert_eq!(percentile(&mut [], 50.0), None);
    }
}
