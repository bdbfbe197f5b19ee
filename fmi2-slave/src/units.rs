//! Units the framework can declare in `UnitDefinitions`, with their SI base-unit
//! exponents. A variable's `unit` must be one of these names (the table check says so
//! otherwise). Every XML declares the project's base set [`ALWAYS_DECLARED`] plus any
//! other unit its variables use.

/// SI base-unit exponents of one unit (FMI 2.0 `BaseUnit`), plus a quantity name used for
/// the generated `SimpleType` of variables that give a unit but no declared type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnitDef {
    /// Unit name as written in the XML (`"N.m"`).
    pub name: &'static str,
    /// Exponent of kg.
    pub kg: i32,
    /// Exponent of m.
    pub m: i32,
    /// Exponent of s.
    pub s: i32,
    /// Exponent of rad.
    pub rad: i32,
    /// Quantity this unit measures in our models (`"Torque"`).
    pub quantity: &'static str,
}

const fn u(
    name: &'static str,
    kg: i32,
    m: i32,
    s: i32,
    rad: i32,
    quantity: &'static str,
) -> UnitDef {
    UnitDef {
        name,
        kg,
        m,
        s,
        rad,
        quantity,
    }
}

/// Every unit known to the framework.
pub const UNITS: &[UnitDef] = &[
    u("1", 0, 0, 0, 0, "Dimensionless"),
    u("s", 0, 0, 1, 0, "Time"),
    u("1/s", 0, 0, -1, 0, "Frequency"),
    u("m", 0, 1, 0, 0, "Length"),
    u("m/s", 0, 1, -1, 0, "Velocity"),
    u("m/s2", 0, 1, -2, 0, "Acceleration"),
    u("kg", 1, 0, 0, 0, "Mass"),
    u("kg.m2", 1, 2, 0, 0, "MomentOfInertia"),
    u("N", 1, 1, -2, 0, "Force"),
    u("N/m", 1, 0, -2, 0, "TranslationalSpringConstant"),
    u("N.s/m", 1, 0, -1, 0, "TranslationalDampingConstant"),
    u("N.m", 1, 2, -2, 0, "Torque"),
    u("N.m/s", 1, 2, -3, 0, "TorqueRate"),
    u("N.m/s2", 1, 2, -4, 0, "TorqueAcceleration"),
    u("N.m/rad", 1, 2, -2, -1, "RotationalSpringConstant"),
    u("N.m.s/rad", 1, 2, -1, -1, "RotationalDampingConstant"),
    u("rad", 0, 0, 0, 1, "Angle"),
    u("rad/s", 0, 0, -1, 1, "AngularVelocity"),
    u("rad/s2", 0, 0, -2, 1, "AngularAcceleration"),
];

/// Units declared in every model description, used or not: the quantities of the
/// elbow models (issue 2 asks for these in both FMUs).
pub const ALWAYS_DECLARED: &[&str] = &["rad", "rad/s", "rad/s2", "N.m", "kg", "m", "kg.m2", "s"];

/// The definition of a unit by name.
pub fn lookup(name: &str) -> Option<&'static UnitDef> {
    UNITS.iter().find(|d| d.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_lookup_finds_them() {
        for d in UNITS {
            assert_eq!(UNITS.iter().filter(|o| o.name == d.name).count(), 1);
            assert_eq!(lookup(d.name), Some(d));
        }
        assert_eq!(lookup("furlong"), None);
        for u in ALWAYS_DECLARED {
            assert!(lookup(u).is_some(), "{u}");
        }
    }

    #[test]
    fn torque_is_newton_metre() {
        let t = lookup("N.m").unwrap();
        assert_eq!((t.kg, t.m, t.s, t.rad), (1, 2, -2, 0));
    }
}
