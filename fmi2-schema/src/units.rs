//! Unit conversion on connections, as FMI 2.0 (section 2.2.2) and SSP 1.0 (section 5.3.3)
//! define it: a value `v` of a unit with `<BaseUnit factor="f" offset="o">` is
//! `f v + o` in the SI base units of its exponents, so between two units of the same
//! exponents `v_to = (f_from v + o_from - o_to) / f_to`.

use crate::model_description::{BaseUnit, ModelDescription};

/// The affine map `v_to = factor * v_from + offset` of a converting connection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conversion {
    /// `f_from / f_to`.
    pub factor: f64,
    /// `(o_from - o_to) / f_to`.
    pub offset: f64,
}

impl Conversion {
    /// The map from unit `from` to unit `to`. Folding the two factors into one rounds
    /// once more than the textbook formula (within 1 ulp of it); what is set on the input
    /// and what its recorded column shows are computed by this same expression.
    pub fn between(from: &BaseUnit, to: &BaseUnit) -> Self {
        Self {
            factor: from.factor / to.factor,
            offset: (from.offset - to.offset) / to.factor,
        }
    }

    /// The converted value.
    #[inline]
    pub fn apply(&self, v: f64) -> f64 {
        self.factor * v + self.offset
    }
}

/// The conversion from `from_unit` (of `from_md`'s `<UnitDefinitions>`) to `to_unit` (of
/// `to_md`'s), or why there is none: a unit not defined or without `<BaseUnit>`,
/// different dimensions, a degenerate factor.
pub fn conversion(
    from_md: &ModelDescription,
    from_unit: &str,
    to_md: &ModelDescription,
    to_unit: &str,
) -> std::result::Result<Conversion, String> {
    let base = |md: &ModelDescription, u: &str| -> std::result::Result<BaseUnit, String> {
        let def = md
            .unit_definitions
            .iter()
            .find(|d| d.name == u)
            .ok_or_else(|| format!("{u:?} is not in the <UnitDefinitions> of {}", md.model_name))?;
        def.base_unit.ok_or_else(|| {
            format!(
                "{u:?} has no <BaseUnit> in the <UnitDefinitions> of {}",
                md.model_name
            )
        })
    };
    let (a, b) = (base(from_md, from_unit)?, base(to_md, to_unit)?);
    if a.exponents != b.exponents {
        let dims = |e: &[i32; 8]| {
            let s: Vec<String> = BaseUnit::EXPONENT_NAMES
                .iter()
                .zip(e)
                .filter(|(_, &x)| x != 0)
                .map(|(n, x)| {
                    if *x == 1 {
                        (*n).to_owned()
                    } else {
                        format!("{n}^{x}")
                    }
                })
                .collect();
            if s.is_empty() {
                "1".to_owned()
            } else {
                s.join(".")
            }
        };
        return Err(format!(
            "different dimensions ({} against {})",
            dims(&a.exponents),
            dims(&b.exponents)
        ));
    }
    let usable = |u: &BaseUnit| u.factor.is_finite() && u.factor != 0.0 && u.offset.is_finite();
    if !(usable(&a) && usable(&b)) {
        return Err("a <BaseUnit> factor is zero or not finite".to_owned());
    }
    Ok(Conversion::between(&a, &b))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(exponents: [i32; 8], factor: f64, offset: f64) -> BaseUnit {
        BaseUnit {
            exponents,
            factor,
            offset,
        }
    }

    #[test]
    fn degrees_to_radians_and_celsius_to_fahrenheit() {
        let rad = unit([0, 0, 0, 0, 0, 0, 0, 1], 1.0, 0.0);
        let deg = unit([0, 0, 0, 0, 0, 0, 0, 1], std::f64::consts::PI / 180.0, 0.0);
        let c = Conversion::between(&rad, &deg);
        assert!((c.apply(std::f64::consts::PI) - 180.0).abs() < 1e-12);
        assert_eq!(
            Conversion::between(&deg, &rad).apply(90.0),
            std::f64::consts::FRAC_PI_2
        );
        // degC: K with offset 273.15; degF: K with factor 5/9, offset 273.15 - 32 * 5/9.
        let k = [0, 0, 0, 0, 1, 0, 0, 0];
        let degc = unit(k, 1.0, 273.15);
        let degf = unit(k, 5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0);
        let to_f = Conversion::between(&degc, &degf);
        assert!(
            (to_f.apply(100.0) - 212.0).abs() < 1e-9,
            "{}",
            to_f.apply(100.0)
        );
        assert!((to_f.apply(-40.0) + 40.0).abs() < 1e-9);
    }
}
