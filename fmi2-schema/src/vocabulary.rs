//! The words of FMI 2.0's `<ScalarVariable>`: its base type, `causality`, `variability`
//! and `initial`, each with the spelling of the schema (`name`, `Display`) and its
//! reading back (`parse`). Shared by the slave, which writes them, and the master, which
//! reads them.

use std::fmt;

/// Declares one family of words: the enum, `ALL`, `name`, `parse` and `Display` from a
/// single list of `Variant = "spelling"`, so each spelling is written once.
macro_rules! words {
    (
        $(#[$meta:meta])*
        pub enum $ty:ident ($what:literal) {
            $( $(#[$vmeta:meta])* $variant:ident = $text:literal, )+
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $ty {
            $( $(#[$vmeta])* $variant, )+
        }

        impl $ty {
            /// Every word, in the order of the schema.
            pub const ALL: &'static [$ty] = &[$($ty::$variant),+];

            #[doc = concat!("The ", $what, " as the schema spells it.")]
            pub fn name(self) -> &'static str {
                match self {
                    $( $ty::$variant => $text, )+
                }
            }

            #[doc = concat!("The word a ", $what, " spells, if it is one (case-sensitive, as the schema).")]
            pub fn parse(s: &str) -> Option<Self> {
                match s {
                    $( $text => Some($ty::$variant), )+
                    _ => None,
                }
            }
        }

        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

words! {
    /// Base type of a scalar variable, as its child element names it.
    pub enum VarType ("element name (`Real`...)") {
        /// `<Real>`: `fmi2Real` (`f64`), exchanged with `fmi2GetReal`/`fmi2SetReal`.
        Real = "Real",
        /// `<Integer>`: `fmi2Integer` (`i32`), exchanged with `fmi2GetInteger`/`fmi2SetInteger`.
        Integer = "Integer",
        /// `<Boolean>`: `fmi2Boolean`, exchanged with `fmi2GetBoolean`/`fmi2SetBoolean`.
        Boolean = "Boolean",
        /// `<String>`: `fmi2String`, exchanged with `fmi2GetString`/`fmi2SetString`.
        String = "String",
        /// `<Enumeration>`: exchanged as an Integer, as the standard says.
        Enumeration = "Enumeration",
    }
}

impl VarType {
    /// The C API type used to exchange values of this type (Enumeration travels as
    /// Integer).
    pub fn exchange_type(self) -> VarType {
        match self {
            VarType::Enumeration => VarType::Integer,
            t => t,
        }
    }
}

words! {
    /// `causality` of a variable (default `local`).
    pub enum Causality ("`causality` attribute value (`parameter`...)") {
        /// Set by the environment before initialization (and after, if tunable).
        Parameter = "parameter",
        /// Computed by the FMU from parameters during initialization.
        CalculatedParameter = "calculatedParameter",
        /// Set by the master at communication points, from connections or sources.
        Input = "input",
        /// Computed by the FMU, read by the master.
        Output = "output",
        /// Internal value, readable if the FMU exposes it.
        Local = "local",
        /// The independent variable (time).
        Independent = "independent",
    }
}

words! {
    /// `variability` of a variable (default `continuous`).
    pub enum Variability ("`variability` attribute value (`constant`...)") {
        /// Never changes; may not be set.
        Constant = "constant",
        /// Fixed after initialization.
        Fixed = "fixed",
        /// Changes only when the master sets it between steps (tunable parameters).
        Tunable = "tunable",
        /// Changes only at communication points (events).
        Discrete = "discrete",
        /// May change continuously (Real only).
        Continuous = "continuous",
    }
}

words! {
    /// `initial` of a variable: how its value is known at initialization.
    pub enum Initial ("`initial` attribute value (`exact`...)") {
        /// Initialized with its start value.
        Exact = "exact",
        /// The start value is a guess for an iteration.
        Approx = "approx",
        /// Computed during initialization; no start value.
        Calculated = "calculated",
    }
}

impl Initial {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_word_reads_back_as_itself() {
        fn round_trip<T: Copy + PartialEq + fmt::Debug>(
            all: &[T],
            name: fn(T) -> &'static str,
            parse: fn(&str) -> Option<T>,
        ) -> Vec<&'static str> {
            for &w in all {
                assert_eq!(parse(name(w)), Some(w));
            }
            all.iter().map(|&w| name(w)).collect()
        }
        assert_eq!(
            round_trip(VarType::ALL, VarType::name, VarType::parse),
            ["Real", "Integer", "Boolean", "String", "Enumeration"]
        );
        assert_eq!(
            round_trip(Causality::ALL, Causality::name, Causality::parse),
            [
                "parameter",
                "calculatedParameter",
                "input",
                "output",
                "local",
                "independent"
            ]
        );
        assert_eq!(
            round_trip(Variability::ALL, Variability::name, Variability::parse),
            ["constant", "fixed", "tunable", "discrete", "continuous"]
        );
        assert_eq!(
            round_trip(Initial::ALL, Initial::name, Initial::parse),
            ["exact", "approx", "calculated"]
        );
        assert_eq!(Causality::parse("Parameter"), None);
        assert_eq!(Causality::Output.to_string(), "output");
    }
}
