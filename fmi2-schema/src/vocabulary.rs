//! The words of FMI 2.0's `<ScalarVariable>`: its base type, `causality`, `variability`
//! and `initial`, each with the spelling of the schema (`name`, `Display`) and its
//! reading back (`parse`). Shared by the slave, which writes them, and the master, which
//! reads them.

use std::fmt;

/// Base type of a scalar variable, as its child element names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VarType {
    /// `<Real>`: `fmi2Real` (`f64`), exchanged with `fmi2GetReal`/`fmi2SetReal`.
    Real,
    /// `<Integer>`: `fmi2Integer` (`i32`), exchanged with `fmi2GetInteger`/`fmi2SetInteger`.
    Integer,
    /// `<Boolean>`: `fmi2Boolean`, exchanged with `fmi2GetBoolean`/`fmi2SetBoolean`.
    Boolean,
    /// `<String>`: `fmi2String`, exchanged with `fmi2GetString`/`fmi2SetString`.
    String,
    /// `<Enumeration>`: exchanged as an Integer, as the standard says.
    Enumeration,
}

impl VarType {
    /// The element name (`"Real"`...).
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        }
    }

    /// The type of an element name, if it is one.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "Real" => VarType::Real,
            "Integer" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Enumeration" => VarType::Enumeration,
            _ => return None,
        })
    }

    /// The C API type used to exchange values of this type (Enumeration travels as
    /// Integer).
    pub fn exchange_type(self) -> VarType {
        match self {
            VarType::Enumeration => VarType::Integer,
            t => t,
        }
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `causality` of a variable (default `local`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Causality {
    /// Set by the environment before initialization (and after, if tunable).
    Parameter,
    /// Computed by the FMU from parameters during initialization.
    CalculatedParameter,
    /// Set by the master at communication points, from connections or sources.
    Input,
    /// Computed by the FMU, read by the master.
    Output,
    /// Internal value, readable if the FMU exposes it.
    Local,
    /// The independent variable (time).
    Independent,
}

impl Causality {
    /// The attribute value (`"parameter"`...).
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }

    /// The causality an attribute value names, if any.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            _ => return None,
        })
    }
}

impl fmt::Display for Causality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `variability` of a variable (default `continuous`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variability {
    /// Never changes; may not be set.
    Constant,
    /// Fixed after initialization.
    Fixed,
    /// Changes only when the master sets it between steps (tunable parameters).
    Tunable,
    /// Changes only at communication points (events).
    Discrete,
    /// May change continuously (Real only).
    Continuous,
}

impl Variability {
    /// The attribute value (`"constant"`...).
    pub fn name(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }

    /// The variability an attribute value names, if any.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "constant" => Variability::Constant,
            "fixed" => Variability::Fixed,
            "tunable" => Variability::Tunable,
            "discrete" => Variability::Discrete,
            "continuous" => Variability::Continuous,
            _ => return None,
        })
    }
}

impl fmt::Display for Variability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `initial` of a variable: how its value is known at initialization.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Initial {
    /// Initialized with its start value.
    Exact,
    /// The start value is a guess for an iteration.
    Approx,
    /// Computed during initialization; no start value.
    Calculated,
}

impl Initial {
    /// The attribute value (`"exact"`...).
    pub fn name(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }

    /// The value an attribute value names, if any.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "exact" => Initial::Exact,
            "approx" => Initial::Approx,
            "calculated" => Initial::Calculated,
            _ => return None,
        })
    }

    /// The standard's default `initial` for a causality/variability pair (FMI 2.0 table
    /// in section 2.2.7); `None` where `initial` must not be given (inputs, independent).
    pub fn default_for(causality: Causality, variability: Variability) -> Option<Initial> {
        use Causality as C;
        use Variability as V;
        match (causality, variability) {
            (C::Input | C::Independent, _) => None,
            (C::Parameter, _) => Some(Initial::Exact),
            (C::CalculatedParameter, _) => Some(Initial::Calculated),
            (C::Output | C::Local, V::Constant) => Some(Initial::Exact),
            (C::Output | C::Local, _) => Some(Initial::Calculated),
        }
    }
}

impl fmt::Display for Initial {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_word_reads_back_as_itself() {
        use VarType as T;
        for t in [T::Real, T::Integer, T::Boolean, T::String, T::Enumeration] {
            assert_eq!(VarType::parse(t.name()), Some(t));
        }
        use Causality as C;
        for c in [
            C::Parameter,
            C::CalculatedParameter,
            C::Input,
            C::Output,
            C::Local,
            C::Independent,
        ] {
            assert_eq!(Causality::parse(c.name()), Some(c));
        }
        use Variability as V;
        for v in [
            V::Constant,
            V::Fixed,
            V::Tunable,
            V::Discrete,
            V::Continuous,
        ] {
            assert_eq!(Variability::parse(v.name()), Some(v));
        }
        for i in [Initial::Exact, Initial::Approx, Initial::Calculated] {
            assert_eq!(Initial::parse(i.name()), Some(i));
        }
        assert_eq!(Causality::parse("Parameter"), None);
    }
}
