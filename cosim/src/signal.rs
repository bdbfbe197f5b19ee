//! Values of any FMI type, and the signals the master computes itself: constants,
//! sines (with their exact derivatives) and CSV tables.

use std::path::Path;

use crate::error::{Error, Result};
use crate::scenario::{Interpolation, SignalKind};
use fmi2_schema::model_description::VarType;

/// A typed value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Real.
    Real(f64),
    /// Integer or Enumeration.
    Integer(i32),
    /// Boolean.
    Boolean(bool),
    /// String.
    String(String),
}

impl Value {
    /// Converts a TOML value to a value of type `ty`, or says why it cannot.
    /// An integer literal is accepted for a Real; nothing else is converted.
    pub fn from_toml(v: &toml::Value, ty: VarType) -> std::result::Result<Value, String> {
        let found = v.type_str();
        match (ty.exchange_type(), v) {
            (VarType::Real, toml::Value::Float(x)) => Ok(Value::Real(*x)),
            (VarType::Real, toml::Value::Integer(i)) => Ok(Value::Real(*i as f64)),
            (VarType::Integer, toml::Value::Integer(i)) => i32::try_from(*i)
                .map(Value::Integer)
                .map_err(|_| format!("{i} does not fit a 32-bit Integer")),
            (VarType::Boolean, toml::Value::Boolean(b)) => Ok(Value::Boolean(*b)),
            (VarType::String, toml::Value::String(s)) => Ok(Value::String(s.clone())),
            (t, _) => Err(format!(
                "the variable is {t}, the value is a TOML {found} ({v})"
            )),
        }
    }
}

/// A signal evaluated by the master at communication points.
#[derive(Clone, Debug)]
pub enum Signal {
    /// Constant.
    Constant(Value),
    /// `offset + a sin(w t + phase)` differentiated `n` times.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency (rad/s).
        omega: f64,
        /// Phase (rad).
        phase: f64,
        /// Offset.
        offset: f64,
        /// Derivative order.
        derivative: u32,
    },
    /// Sum of sines, differentiated `derivative` times.
    MultiSine {
        /// (amplitude, angular frequency, phase) of each term.
        terms: Vec<(f64, f64, f64)>,
        /// Offset.
        offset: f64,
        /// Derivative order.
        derivative: u32,
    },
    /// Table lookup.
    Table {
        /// Sample times, strictly increasing.
        times: Vec<f64>,
        /// Values at those times.
        values: Vec<f64>,
        /// Interpolation.
        interpolation: Interpolation,
        /// Index of the last interval used; times advance, so lookups are O(1) amortized.
        cursor: usize,
    },
}

impl Signal {
    /// Builds a signal of type `ty` from its scenario description; table files are
    /// read now (relative to `base`).
    pub fn build(
        kind: &SignalKind,
        ty: VarType,
        base: &Path,
    ) -> std::result::Result<Signal, String> {
        match kind {
            SignalKind::Constant { value } => Value::from_toml(value, ty).map(Signal::Constant),
            _ if ty.exchange_type() != VarType::Real => Err(format!(
                "only a constant can drive a {ty} variable; sines and tables are Real"
            )),
            SignalKind::Sine {
                amplitude,
                angular_frequency,
                phase,
                offset,
                derivative,
            } => Ok(Signal::Sine {
                amplitude: *amplitude,
                omega: *angular_frequency,
                phase: *phase,
                offset: *offset,
                derivative: *derivative,
            }),
            SignalKind::MultiSine {
                terms,
                offset,
                derivative,
            } => Ok(Signal::MultiSine {
                terms: terms.clone(),
                offset: *offset,
                derivative: *derivative,
            }),
            SignalKind::Table {
                file,
                column,
                interpolation,
            } => {
                let path = base.join(file);
                let (times, values) = read_table(&path, column).map_err(|e| e.to_string())?;
                Ok(Signal::Table {
                    times,
                    values,
                    interpolation: *interpolation,
                    cursor: 0,
                })
            }
        }
    }

    /// The FMI type this signal produces.
    pub fn var_type(&self) -> VarType {
        match self {
            Signal::Constant(Value::Integer(_)) => VarType::Integer,
            Signal::Constant(Value::Boolean(_)) => VarType::Boolean,
            Signal::Constant(Value::String(_)) => VarType::String,
            _ => VarType::Real,
        }
    }

    /// The Real value at time `t` (NaN for a non-Real constant, which the plan never
    /// asks for).
    pub fn real_at(&mut self, t: f64) -> f64 {
        match self {
            Signal::Constant(Value::Real(x)) => *x,
            Signal::Constant(_) => f64::NAN,
            Signal::Sine {
                amplitude,
                omega,
                phase,
                offset,
                derivative,
            } => {
                // d^n/dt^n sin(w t + p) = w^n sin(w t + p + n pi/2).
                let n = *derivative;
                if n == 0 {
                    // The same value as the general formula (w^0 = 1 and + 0 are exact),
                    // without the call to powi: this runs at every step.
                    return *offset + *amplitude * (*omega * t + *phase).sin();
                }
                let arg = *omega * t + *phase + n as f64 * std::f64::consts::FRAC_PI_2;
                *amplitude * omega.powi(n as i32) * arg.sin()
            }
            Signal::MultiSine {
                terms,
                offset,
                derivative,
            } => {
                let n = *derivative;
                let shift = n as f64 * std::f64::consts::FRAC_PI_2;
                let base = if n == 0 { *offset } else { 0.0 };
                base + terms
                    .iter()
                    .map(|&(a, w, p)| a * w.powi(n as i32) * (w * t + p + shift).sin())
                    .sum::<f64>()
            }
            Signal::Table {
                times,
                values,
                interpolation,
                cursor,
            } => {
                let last = times.len() - 1;
                if t <= times[0] {
                    return values[0];
                }
                if t >= times[last] {
                    return values[last];
                }
                // Move the cursor so that times[i] <= t < times[i + 1].
                let mut i = (*cursor).min(last - 1);
                while i > 0 && times[i] > t {
                    i -= 1;
                }
                while times[i + 1] <= t {
                    i += 1;
                }
                *cursor = i;
                match interpolation {
                    Interpolation::Step => values[i],
                    Interpolation::Linear => {
                        let w = (t - times[i]) / (times[i + 1] - times[i]);
                        values[i] + w * (values[i + 1] - values[i])
                    }
                }
            }
        }
    }
}

/// Reads time (first column) and `column` from a CSV file with a header row: times
/// finite and increasing, values finite (a NaN in a table would drive an input with
/// NaN), at least one row.
pub fn read_table(path: &Path, column: &str) -> Result<(Vec<f64>, Vec<f64>)> {
    let bad = |message: String| Error::Invalid {
        context: path.display().to_string(),
        message,
    };
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| bad(e.to_string()))?;
    let headers = rd.headers().map_err(|e| bad(e.to_string()))?.clone();
    let names: Vec<&str> = headers.iter().collect();
    let col = names.iter().position(|h| *h == column).ok_or_else(|| {
        let s = fmi2_schema::model_description::closest(column, names.iter().copied());
        bad(format!(
            "no column {column:?}{}",
            if s.is_empty() {
                String::new()
            } else {
                format!(" (did you mean {}?)", s.join(", "))
            }
        ))
    })?;
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for (row, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|e| bad(e.to_string()))?;
        let num = |i: usize| -> Result<f64> {
            rec.get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .ok_or_else(|| bad(format!("row {}: column {} is not a number", row + 2, i + 1)))
        };
        let t = num(0)?;
        if !t.is_finite() {
            return Err(bad(format!("row {}: time {t} is not finite", row + 2)));
        }
        if let Some(&prev) = times.last() {
            if t <= prev {
                return Err(bad(format!("row {}: time {t} does not increase", row + 2)));
            }
        }
        let v = num(col)?;
        if !v.is_finite() {
            return Err(bad(format!(
                "row {}: column {column:?} is {v}, not a finite number",
                row + 2
            )));
        }
        times.push(t);
        values.push(v);
    }
    if times.is_empty() {
        return Err(bad("the table has no rows".into()));
    }
    Ok((times, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_derivatives_match_finite_differences() {
        let mk = |n| Signal::Sine {
            amplitude: 1.57,
            omega: 1.0,
            phase: 1.5 * std::f64::consts::PI,
            offset: 1.5,
            derivative: n,
        };
        let (mut s0, mut s1, mut s2) = (mk(0), mk(1), mk(2));
        let (t, d) = (0.7, 1e-5);
        let fd1 = (s0.real_at(t + d) - s0.real_at(t - d)) / (2.0 * d);
        let fd2 = (s1.real_at(t + d) - s1.real_at(t - d)) / (2.0 * d);
        assert!((s1.real_at(t) - fd1).abs() < 1e-8);
        assert!((s2.real_at(t) - fd2).abs() < 1e-8);
        // The paper's reference starts at its minimum: 1.5 - 1.57.
        assert!((s0.real_at(0.0) - (1.5 - 1.57)).abs() < 1e-12);
    }

    #[test]
    fn multisine_derivatives_match_finite_differences() {
        let mk = |n| Signal::MultiSine {
            terms: vec![(0.45, 2.0, -1.0), (0.3, 5.0, 0.5), (0.12, 9.0, 2.0)],
            offset: 1.15,
            derivative: n,
        };
        let (mut s0, mut s1, mut s2) = (mk(0), mk(1), mk(2));
        let (t, d) = (0.7, 1e-5);
        let fd1 = (s0.real_at(t + d) - s0.real_at(t - d)) / (2.0 * d);
        let fd2 = (s1.real_at(t + d) - s1.real_at(t - d)) / (2.0 * d);
        assert!((s1.real_at(t) - fd1).abs() < 1e-7);
        assert!((s2.real_at(t) - fd2).abs() < 1e-6);
        let at0 = 1.15 + 0.45 * (-1.0f64).sin() + 0.3 * 0.5f64.sin() + 0.12 * 2.0f64.sin();
        assert!((s0.real_at(0.0) - at0).abs() < 1e-12);
    }

    #[test]
    fn table_linear_and_step() {
        let mk = |interpolation| Signal::Table {
            times: vec![0.0, 1.0, 2.0],
            values: vec![0.0, 10.0, 0.0],
            interpolation,
            cursor: 0,
        };
        let mut lin = mk(Interpolation::Linear);
        let mut st = mk(Interpolation::Step);
        assert_eq!(lin.real_at(0.5), 5.0);
        assert_eq!(lin.real_at(1.5), 5.0);
        assert_eq!(lin.real_at(0.25), 2.5); // going back in time works too
        assert_eq!(lin.real_at(9.0), 0.0);
        assert_eq!(st.real_at(0.99), 0.0);
        assert_eq!(st.real_at(1.0), 10.0);
        assert_eq!(st.real_at(-1.0), 0.0);
    }

    #[test]
    fn typed_constants() {
        assert_eq!(
            Value::from_toml(&toml::Value::Integer(3), VarType::Real),
            Ok(Value::Real(3.0))
        );
        let e = Value::from_toml(&toml::Value::String("x".into()), VarType::Real).unwrap_err();
        assert!(e.contains("Real") && e.contains("string"), "{e}");
        assert!(Value::from_toml(&toml::Value::Float(1.0), VarType::Integer).is_err());
    }
}
