//! The settings of a run's metrics checked before anything runs, so that `check`
//! refuses what `run` would refuse after simulating, or compute as `null` without a
//! word.

use crate::error::{Error, Result};
use crate::scenario::{After, MetricKind, MetricSpec};

/// Kinds that compare the signal with a reference.
fn needs_reference(kind: MetricKind) -> bool {
    !matches!(
        kind,
        MetricKind::Rms | MetricKind::MaxAbs | MetricKind::Final
    )
}

/// Checks every metric of one run: the keys its kind needs are there, every number is
/// finite and in its range, and `after` names settle_time metrics of the run. Errors
/// name the run, the metric and the key.
pub fn validate(run: &str, metrics: &[MetricSpec]) -> Result<()> {
    for (i, m) in metrics.iter().enumerate() {
        let bad = |message: String| Error::Invalid {
            context: format!("run {run:?}: metric {:?}", m.name),
            message,
        };
        let kind = serde_kind(m.kind);
        if needs_reference(m.kind) && m.reference.is_none() {
            return Err(bad(format!("kind {kind:?} needs a reference")));
        }
        let settle = m.kind == MetricKind::SettleTime;
        if settle {
            match (m.band, m.band_fraction) {
                (Some(_), Some(_)) => {
                    return Err(bad(
                        "band and band_fraction are both given; settle_time needs exactly one"
                            .into(),
                    ))
                }
                (None, None) => return Err(bad("settle_time needs band or band_fraction".into())),
                _ => {}
            }
        }
        let range = |key: &str, v: Option<f64>, ok: fn(f64) -> bool, what: &str| match v {
            Some(x) if !ok(x) => Err(bad(format!("{key} = {x} must be {what}"))),
            _ => Ok(()),
        };
        range(
            "band",
            m.band,
            |x| x.is_finite() && x >= 0.0,
            "finite and >= 0",
        )?;
        range(
            "band_fraction",
            m.band_fraction,
            |x| x.is_finite() && x >= 0.0,
            "finite and >= 0",
        )?;
        if m.kind == MetricKind::RelErrPercentile && m.percentile.is_none() {
            return Err(bad("rel_err_percentile needs percentile".into()));
        }
        range(
            "percentile",
            m.percentile,
            |x| (0.0..=100.0).contains(&x),
            "in [0, 100]",
        )?;
        range(
            "min_fraction",
            m.min_fraction,
            |x| (0.0..=1.0).contains(&x),
            "in [0, 1] (a fraction of max |reference|)",
        )?;
        range(
            "jump_threshold",
            m.jump_threshold,
            |x| x.is_finite() && x > 0.0,
            "finite and > 0",
        )?;
        range(
            "jump_window",
            m.jump_window,
            |x| x.is_finite() && x >= 0.0,
            "finite and >= 0",
        )?;
        if let Some(after) = &m.after {
            // A settle_time metric may start at the settling time of one listed before
            // it; any other metric at that of any settle_time metric of the run.
            let settle_before = if settle { &metrics[..i] } else { metrics };
            check_after(after, settle_before, settle).map_err(bad)?;
        }
    }
    Ok(())
}

/// `settle`: the metrics whose settling time `after` may name (`before`: only those
/// listed before a settle_time metric).
fn check_after(
    after: &After,
    settle: &[MetricSpec],
    before: bool,
) -> std::result::Result<(), String> {
    match after {
        After::Time(t) if !t.is_finite() => Err(format!("after = {t} must be a finite time")),
        After::Time(_) => Ok(()),
        After::Metric(name) => {
            if settle
                .iter()
                .any(|m| &m.name == name && m.kind == MetricKind::SettleTime)
            {
                Ok(())
            } else {
                let names = settle
                    .iter()
                    .filter(|m| m.kind == MetricKind::SettleTime)
                    .map(|m| m.name.as_str());
                let near = fmi2_schema::model_description::closest(name, names);
                let hint = if near.is_empty() {
                    String::new()
                } else {
                    format!(" (did you mean {}?)", near.join(", "))
                };
                Err(format!(
                    "after = {name:?} is not a settle_time metric of this run{}{hint}",
                    if before {
                        " listed before this one"
                    } else {
                        ""
                    }
                ))
            }
        }
        After::Latest(list) if list.is_empty() => {
            Err("after = [] is empty; give a time or settle_time metrics".into())
        }
        After::Latest(list) => list.iter().try_for_each(|a| check_after(a, settle, before)),
    }
}

/// The kind as written in the scenario.
fn serde_kind(kind: MetricKind) -> &'static str {
    match kind {
        MetricKind::RmsError => "rms_error",
        MetricKind::MaxAbsError => "max_abs_error",
        MetricKind::SettleTime => "settle_time",
        MetricKind::Nrmse => "nrmse",
        MetricKind::RelErrPercentile => "rel_err_percentile",
        MetricKind::Rms => "rms",
        MetricKind::MaxAbs => "max_abs",
        MetricKind::Final => "final",
        MetricKind::NrmseOutsideJumps => "nrmse_outside_jumps",
        MetricKind::JumpCount => "jump_count",
        MetricKind::AbsShare => "abs_share",
    }
}
