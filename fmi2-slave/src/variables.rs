//! Variable tables: one declaration per FMU gives the Rust struct of its variables, the
//! get/set dispatch by value reference and the `ModelVariables` of `modelDescription.xml`.
//!
//! A model declares its variables with [`variables!`](macro@crate::variables); the macro writes a
//! plain struct (one public field per declared variable or array of variables) and
//! implements [`Variables`] for it, whose [`Table`] lists every scalar variable with its
//! attributes and two accessor functions. Nothing else in the project names a value
//! reference by hand.

use std::collections::HashMap;
use std::fmt;

pub use fmi2_schema::vocabulary::{Causality, Initial, VarType, Variability};

/// One value of any FMI type, as read from or written to a variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A Real.
    Real(f64),
    /// An Integer.
    Integer(i32),
    /// A Boolean.
    Boolean(bool),
    /// A String.
    String(String),
}

impl Value {
    /// The FMI type of this value.
    pub fn var_type(&self) -> VarType {
        match self {
            Value::Real(_) => VarType::Real,
            Value::Integer(_) => VarType::Integer,
            Value::Boolean(_) => VarType::Boolean,
            Value::String(_) => VarType::String,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x:?}"),
            Value::Integer(x) => write!(f, "{x}"),
            Value::Boolean(x) => write!(f, "{x}"),
            Value::String(x) => write!(f, "{x:?}"),
        }
    }
}

/// A Rust type that can hold FMI variables: a scalar (`f64`, `i32`, `bool`, `String`)
/// or an array of them, nested to any depth (`[f64; 2]`, `[[f64; 2]; 5]`).
///
/// An array field holds `LEN` scalar variables with consecutive value references, named
/// with the structured convention: `F0[1]`, `F0[2]`, `L0[1,1]` ... `L0[5,2]` (row-major,
/// indices from 1).
pub trait Field {
    /// FMI type of every element.
    const TYPE: VarType;
    /// Number of scalar variables in the field.
    const LEN: usize;
    /// Value of element `i` (`i < LEN`).
    fn get(&self, i: usize) -> Value;
    /// Writes element `i`; `false` (and nothing written) if the value has another type.
    fn set(&mut self, i: usize, value: Value) -> bool;
    /// Structured-name indices of element `i`, from 1 (empty for a scalar).
    fn indices(i: usize) -> Vec<usize>;
}

macro_rules! scalar_field {
    ($t:ty, $variant:ident) => {
        impl Field for $t {
            const TYPE: VarType = VarType::$variant;
            const LEN: usize = 1;
            fn get(&self, _i: usize) -> Value {
                Value::$variant(self.clone())
            }
            fn set(&mut self, _i: usize, value: Value) -> bool {
                match value {
                    Value::$variant(v) => {
                        *self = v;
                        true
                    }
                    _ => false,
                }
            }
            fn indices(_i: usize) -> Vec<usize> {
                Vec::new()
            }
        }
    };
}
scalar_field!(f64, Real);
scalar_field!(i32, Integer);
scalar_field!(bool, Boolean);
scalar_field!(String, String);

impl<T: Field, const N: usize> Field for [T; N] {
    const TYPE: VarType = T::TYPE;
    const LEN: usize = N * T::LEN;
    fn get(&self, i: usize) -> Value {
        self[i / T::LEN].get(i % T::LEN)
    }
    fn set(&mut self, i: usize, value: Value) -> bool {
        self[i / T::LEN].set(i % T::LEN, value)
    }
    fn indices(i: usize) -> Vec<usize> {
        let mut v = vec![i / T::LEN + 1];
        v.extend(T::indices(i % T::LEN));
        v
    }
}

/// One entry of a variable's `depends_on`: a field, all of it or only the element at the
/// same position as the variable's own (`excitation[i]` in the macro, for one muscle's
/// output depending on that muscle's input).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dep {
    /// The Rust field depended on.
    pub field: &'static str,
    /// Only its element at the dependent variable's own position.
    pub same_element: bool,
}

/// A list of [`Dep`]s, for a set of dependencies many variables share: declared once
/// as a `const` and named in [`variables!`](crate::variables!) as `depends_on: SET`.
/// `deps![a, b, c[i]]` is the same list as `depends_on: [a, b, c[i]]`.
///
/// ```
/// use fmi2_slave::variables::Dep;
/// const DESIGN: [Dep; 2] = fmi2_slave::deps![m, l];
/// assert_eq!(DESIGN[1], Dep { field: "l", same_element: false });
/// ```
#[macro_export]
macro_rules! deps {
    ($($dep:ident $([$each:ident])?),* $(,)?) => {
        [$($crate::variables::Dep {
            field: ::std::stringify!($dep),
            same_element: $crate::__fmi2_present!($($each)?),
        }),*]
    };
}

/// `a` followed by `b`, in a `const` (a named set that extends another):
/// `const MORE: [Dep; SET.len() + 1] = concat_deps(&SET, &deps![x]);`. A length `N`
/// other than `a.len() + b.len()` stops the build (a panic in const evaluation).
pub const fn concat_deps<const N: usize>(a: &[Dep], b: &[Dep]) -> [Dep; N] {
    assert!(
        N == a.len() + b.len(),
        "concat_deps: N is not a.len() + b.len()"
    );
    let mut out = [Dep {
        field: "",
        same_element: false,
    }; N];
    let mut i = 0;
    while i < N {
        out[i] = if i < a.len() { a[i] } else { b[i - a.len()] };
        i += 1;
    }
    out
}

/// Reads one element of one field of a variables struct.
pub type Getter<V> = fn(&V, usize) -> Value;
/// Writes one element of one field; `false` on a type mismatch.
pub type Setter<V> = fn(&mut V, usize, Value) -> bool;

/// Everything the framework knows about one scalar variable.
pub struct Variable<V> {
    /// Full name (`theta`, `F0[1]`, `L0[3,2]`).
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// FMI type.
    pub var_type: VarType,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial` as written in the declaration (`None`: the standard's default).
    pub declared_initial: Option<Initial>,
    /// Whether the declaration gives a start value (the field's value in
    /// `V::default()` is then the XML `start`).
    pub has_start: bool,
    /// Unit (a name known to [`crate::units`]), if any.
    pub unit: Option<&'static str>,
    /// Declared type name (a `SimpleType` generated in `TypeDefinitions`), if any.
    pub declared_type: Option<&'static str>,
    /// Description (of a keyed array's element: with its key put in).
    pub description: std::borrow::Cow<'static, str>,
    /// Rust field holding it.
    pub field: &'static str,
    /// Element of the field (0 for scalars).
    pub element: usize,
    /// What this variable depends on (outputs, calculated parameters), or `None` for
    /// "not declared" (the XML then omits `dependencies`: depends on everything); see
    /// [`Variable::depends_on_variable`].
    pub depends_on: Option<&'static [Dep]>,
    getter: Getter<V>,
    setter: Setter<V>,
}

impl<V> Variable<V> {
    /// `initial` in effect (declared, or the standard's default).
    pub fn initial(&self) -> Option<Initial> {
        self.declared_initial
            .or_else(|| Initial::default_for(self.causality, self.variability))
    }

    /// Reads this variable from `vars`.
    pub fn get(&self, vars: &V) -> Value {
        (self.getter)(vars, self.element)
    }

    /// Writes this variable in `vars`; `false` on a type mismatch.
    pub fn set(&self, vars: &mut V, value: Value) -> bool {
        (self.setter)(vars, self.element, value)
    }

    /// Whether this variable declares a dependency on `other`: its `depends_on` names
    /// `other`'s field, whole or (for a per-element entry) at this variable's position.
    /// `None` when it declares none (it then depends on everything).
    pub fn depends_on_variable(&self, other: &Variable<V>) -> Option<bool> {
        self.depends_on.map(|deps| {
            deps.iter().any(|d| {
                d.field == other.field && (!d.same_element || other.element == self.element)
            })
        })
    }

    /// `"value reference 3 (theta)"`, for messages.
    pub fn label(&self) -> String {
        format!("value reference {} ({})", self.vr, self.name)
    }
}

impl<V> fmt::Debug for Variable<V> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Variable")
            .field("name", &self.name)
            .field("vr", &self.vr)
            .field("type", &self.var_type)
            .field("causality", &self.causality)
            .field("variability", &self.variability)
            .field("initial", &self.initial())
            .field("unit", &self.unit)
            .finish()
    }
}

/// One field of a declaration, as the [`variables!`](macro@crate::variables) macro hands it to
/// [`Table::from_fields`]. Not meant to be written by hand.
#[doc(hidden)]
pub struct FieldDecl<V> {
    pub field: &'static str,
    pub name: &'static str,
    pub keys: Option<&'static [&'static str]>,
    pub vr: u32,
    pub var_type: VarType,
    pub len: usize,
    pub indices: fn(usize) -> Vec<usize>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub has_start: bool,
    pub unit: Option<&'static str>,
    pub declared_type: Option<&'static str>,
    pub description: &'static str,
    pub depends_on: Option<&'static [Dep]>,
    pub getter: Getter<V>,
    pub setter: Setter<V>,
}

/// The variable table of one model: every scalar variable, sorted by value reference.
pub struct Table<V> {
    variables: Vec<Variable<V>>,
    /// Value reference -> position in `variables` ([`NO_VARIABLE`] where none has it),
    /// when the references are compact enough for a direct index; empty otherwise, and
    /// lookups bisect `variables` (sorted by reference). Get and set look up every
    /// reference at every communication step: a direct index is one load.
    index: Vec<u32>,
    problems: Vec<String>,
}

/// Marks a value reference no variable has in [`Table`]'s direct index.
const NO_VARIABLE: u32 = u32::MAX;

impl<V: Variables> Table<V> {
    /// Builds the table from the macro's field declarations, and checks it (see
    /// [`Table::check`]).
    #[doc(hidden)]
    pub fn from_fields(fields: Vec<FieldDecl<V>>) -> Self {
        let mut variables = Vec::new();
        let mut problems = Vec::new();
        for f in &fields {
            if let Some(keys) = f.keys {
                if keys.len() != f.len || (f.indices)(0).len() != 1 {
                    problems.push(format!(
                        "field {}: {} keys for {} elements (keys name the elements of a \
                         one-dimensional array, one each)",
                        f.field,
                        keys.len(),
                        f.len
                    ));
                }
            }
            for i in 0..f.len {
                let idx = (f.indices)(i);
                let key = f.keys.and_then(|k| k.get(i));
                let name = match key {
                    // A keyed array: `excitation.TRIlong`.
                    Some(key) => format!("{}.{key}", f.name),
                    None if idx.is_empty() => f.name.to_string(),
                    None => {
                        let list: Vec<String> = idx.iter().map(|k| k.to_string()).collect();
                        format!("{}[{}]", f.name, list.join(","))
                    }
                };
                let description = match key {
                    Some(key) => f.description.replace("{key}", key).into(),
                    None => f.description.into(),
                };
                variables.push(Variable {
                    name,
                    vr: f.vr + i as u32,
                    var_type: f.var_type,
                    causality: f.causality,
                    variability: f.variability,
                    declared_initial: f.initial,
                    has_start: f.has_start,
                    unit: f.unit,
                    declared_type: f.declared_type,
                    description,
                    field: f.field,
                    element: i,
                    depends_on: f.depends_on,
                    getter: f.getter,
                    setter: f.setter,
                });
            }
        }
        variables.sort_by_key(|v| v.vr);
        for w in variables.windows(2) {
            if w[0].vr == w[1].vr {
                problems.push(format!("value reference {} is used twice", w[0].vr));
            }
        }
        // A direct index unless the references are sparse (it would then cost more
        // memory than 16 entries per variable).
        let max_vr = variables.last().map_or(0, |v| v.vr as usize);
        let mut index = Vec::new();
        if max_vr < 16 * variables.len() + 1024 {
            index = vec![NO_VARIABLE; max_vr + 1];
            for (k, v) in variables.iter().enumerate() {
                index[v.vr as usize] = k as u32;
            }
        }
        let mut table = Table {
            variables,
            index,
            problems,
        };
        table.problems.extend(table.rule_problems());
        table
    }

    /// All scalar variables, in value-reference order.
    pub fn variables(&self) -> &[Variable<V>] {
        &self.variables
    }

    /// The variable with this value reference.
    pub fn by_vr(&self, vr: u32) -> Option<&Variable<V>> {
        self.position(vr).map(|k| &self.variables[k])
    }

    /// Position (from 0) of the variable with this value reference in
    /// [`Table::variables`]; the XML index is this plus one.
    pub fn position(&self, vr: u32) -> Option<usize> {
        if self.index.is_empty() {
            return self.variables.binary_search_by_key(&vr, |v| v.vr).ok();
        }
        match self.index.get(vr as usize) {
            Some(&k) if k != NO_VARIABLE => Some(k as usize),
            _ => None,
        }
    }

    /// The variable with this full name.
    pub fn by_name(&self, name: &str) -> Option<&Variable<V>> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Every scalar variable of one Rust field.
    pub fn of_field<'a>(&'a self, field: &'a str) -> impl Iterator<Item = &'a Variable<V>> {
        self.variables.iter().filter(move |v| v.field == field)
    }

    /// `Ok` if the declaration obeys the standard's rules, else every problem found:
    /// duplicate value references or names, causality/variability/initial combinations
    /// the standard forbids, start values missing or forbidden, unknown units, unknown
    /// dependency fields, a declared type used with two units.
    pub fn check(&self) -> Result<(), Vec<String>> {
        if self.problems.is_empty() {
            Ok(())
        } else {
            Err(self.problems.clone())
        }
    }

    fn rule_problems(&self) -> Vec<String> {
        use Causality as C;
        use Variability as Va;
        let mut p = Vec::new();
        let mut names = HashMap::new();
        let mut types: HashMap<&str, Option<&str>> = HashMap::new();
        for v in &self.variables {
            let who = format!("variable {} (value reference {})", v.name, v.vr);
            if names.insert(v.name.as_str(), v.vr).is_some() {
                p.push(format!("{who}: name used twice"));
            }
            if v.name.is_empty() {
                p.push(format!("{who}: empty name"));
            }
            match (v.causality, v.variability) {
                (C::Parameter | C::CalculatedParameter, Va::Fixed | Va::Tunable) => {}
                (C::Parameter | C::CalculatedParameter, other) => p.push(format!(
                    "{who}: a {} must be fixed or tunable, not {}",
                    v.causality.name(),
                    other.name()
                )),
                (C::Input, Va::Constant | Va::Fixed | Va::Tunable) => p.push(format!(
                    "{who}: an input must be discrete or continuous, not {}",
                    v.variability.name()
                )),
                (C::Independent, Va::Continuous) => {}
                (C::Independent, _) => p.push(format!("{who}: independent must be continuous")),
                _ => {}
            }
            if v.variability == Va::Continuous && v.var_type != VarType::Real {
                p.push(format!("{who}: only Real variables can be continuous"));
            }
            if v.causality == C::Independent && v.var_type != VarType::Real {
                p.push(format!("{who}: the independent variable must be Real"));
            }
            if let Some(init) = v.declared_initial {
                let allowed: &[Initial] = match (v.causality, v.variability) {
                    (C::Input | C::Independent, _) => &[],
                    (C::Parameter, _) => &[Initial::Exact],
                    (C::CalculatedParameter, _) => &[Initial::Approx, Initial::Calculated],
                    (C::Output | C::Local, Va::Constant) => &[Initial::Exact],
                    (C::Output | C::Local, _) => {
                        &[Initial::Exact, Initial::Approx, Initial::Calculated]
                    }
                };
                if !allowed.contains(&init) {
                    p.push(format!(
                        "{who}: initial=\"{}\" is not allowed for causality {} and variability {}",
                        init.name(),
                        v.causality.name(),
                        v.variability.name()
                    ));
                }
            }
            let needs_start = v.causality == C::Input
                || matches!(v.initial(), Some(Initial::Exact | Initial::Approx));
            let forbids_start =
                v.causality == C::Independent || v.initial() == Some(Initial::Calculated);
            if needs_start && !v.has_start {
                p.push(format!("{who}: needs a start value"));
            }
            if forbids_start && v.has_start {
                p.push(format!(
                    "{who}: must not have a start value (initial={})",
                    v.initial().map_or("none", Initial::name)
                ));
            }
            if v.unit.is_some() && v.var_type != VarType::Real {
                p.push(format!("{who}: only Real variables have a unit"));
            }
            if v.declared_type.is_some() && v.var_type != VarType::Real {
                p.push(format!(
                    "{who}: declared_type is only supported for Real variables"
                ));
            }
            if let Some(u) = v.unit {
                if crate::units::lookup(u).is_none() {
                    p.push(format!(
                        "{who}: unit {u:?} is not known to fmi2_slave::units; add it there"
                    ));
                }
            }
            if let Some(t) = v.declared_type {
                if self.variables.iter().any(|o| o.name == t) {
                    p.push(format!(
                        "{who}: declared type {t:?} has the name of a variable"
                    ));
                }
                match types.get(t) {
                    Some(u) if *u != v.unit => p.push(format!(
                        "{who}: declared type {t:?} is used with units {:?} and {:?}",
                        u, v.unit
                    )),
                    _ => {
                        types.insert(t, v.unit);
                    }
                }
            }
            if let Some(deps) = v.depends_on {
                if !matches!(v.causality, C::Output | C::CalculatedParameter | C::Local) {
                    p.push(format!(
                        "{who}: depends_on is only meaningful for outputs, calculated \
                         parameters and locals"
                    ));
                }
                for d in deps {
                    let Some(o) = self.variables.iter().find(|o| o.field == d.field) else {
                        p.push(format!(
                            "{who}: depends_on names unknown field {:?}",
                            d.field
                        ));
                        continue;
                    };
                    if d.same_element {
                        let len =
                            |field| self.variables.iter().filter(|o| o.field == field).count();
                        if len(o.field) != len(v.field) {
                            p.push(format!(
                                "{who}: depends_on {}[i] needs a field of as many elements as {}",
                                d.field, v.field
                            ));
                        }
                    }
                }
            }
        }
        p
    }
}

/// A struct of model variables, declared with [`variables!`](macro@crate::variables).
pub trait Variables: Default + Clone + Send + 'static {
    /// A new table (built on every call, in microseconds: keep it where it is used
    /// repeatedly; each FMU instance holds its own). It is deliberately not cached in a
    /// `static`: a heap-allocated static in a shared library is leaked every time a master
    /// unloads the library.
    fn table() -> Table<Self>;
}

/// `Default::default()` or the declared start expression (used by the macro).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_start {
    () => {
        ::std::default::Default::default()
    };
    ($e:expr) => {
        $e
    };
}

/// `true` if a token group is present (used by the macro).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_present {
    () => {
        false
    };
    ($($t:tt)+) => {
        true
    };
}

/// `Some(value)` or `None` (used by the macro).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_opt {
    () => {
        ::std::option::Option::None
    };
    ($e:expr) => {
        ::std::option::Option::Some($e)
    };
}

/// A `depends_on` as a `&'static [Dep]`: a list `[a, b[i]]` or a named set (used by
/// the macro).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_deps {
    ([$($dep:ident $([$each:ident])?),* $(,)?]) => {
        &$crate::deps![$($dep $([$each])?),*]
    };
    ($set:ident) => {
        &$set
    };
}

/// `Some(Initial::X)` or `None` (used by the macro).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_initial {
    () => {
        ::std::option::Option::None
    };
    ($i:ident) => {
        ::std::option::Option::Some($crate::Initial::$i)
    };
}

/// Declares a model's variables: the struct, its [`Default`] (the start values) and its
/// [`Variables`] table, from one list.
///
/// Every entry is a Rust field with its FMI attributes, in this order (keys in brackets
/// are optional):
///
/// ```text
/// /// optional extra doc lines
/// field: RustType {
///     vr: <u32>,                   // first value reference (arrays: consecutive)
///     name: "<FMI name>",          // arrays get [i] / [i,j] appended, or .key:
///     [keys: <&'static [&str]>,]   // one name per element of a 1-D array: name.key,
///                                  // and {key} in the description replaced by it
///     causality: Parameter | CalculatedParameter | Input | Output | Local | Independent,
///     variability: Constant | Fixed | Tunable | Discrete | Continuous,
///     [initial: Exact | Approx | Calculated,]
///     [start: <expr of RustType>,] // value in Default and start="" in the XML
///     [unit: "<unit>",]            // see fmi2_slave::units
///     [declared_type: "<Name>",]   // SimpleType name, e.g. "Angle"
///     description: "<text>",       // also the field's doc comment
///     [depends_on: [field, ...],]  // outputs / calculated parameters; field[i]: only
///                                  // the element at this variable's own position;
///                                  // or a named set: depends_on: SET (see deps!)
/// },
/// ```
///
/// `RustType` is `f64` (Real), `i32` (Integer), `bool` (Boolean), `String` (String), or an
/// array of one of them, nested as deep as needed.
///
/// ```
/// fmi2_slave::variables! {
///     /// Variables of a damped spring.
///     pub struct SpringVars {
///         k: f64 {
///             vr: 0, name: "k", causality: Parameter, variability: Fixed,
///             start: 4.0, unit: "N/m", description: "Stiffness",
///         },
///         gains: [f64; 2] {
///             vr: 1, name: "K", causality: Parameter, variability: Tunable,
///             start: [1.0, 2.0], description: "Feedback gains",
///         },
///         x: f64 {
///             vr: 3, name: "body.x", causality: Output, variability: Continuous,
///             unit: "m", description: "Position", depends_on: [],
///         },
///     }
/// }
/// use fmi2_slave::Variables;
/// let table = SpringVars::table();
/// assert_eq!(table.by_vr(2).unwrap().name, "K[2]");
/// assert_eq!(SpringVars::default().gains, [1.0, 2.0]);
/// assert!(table.check().is_ok());
/// ```
#[macro_export]
macro_rules! variables {
    (
        $(#[$smeta:meta])*
        $svis:vis struct $sname:ident {
            $(
                $(#[$fmeta:meta])*
                $field:ident : $fty:ty {
                    vr: $vr:expr,
                    name: $vname:expr,
                    $(keys: $keys:expr,)?
                    causality: $caus:ident,
                    variability: $vari:ident,
                    $(initial: $init:ident,)?
                    $(start: $start:expr,)?
                    $(unit: $unit:expr,)?
                    $(declared_type: $dtype:expr,)?
                    description: $desc:literal
                    $(, depends_on: $deps:tt)?
                    $(,)?
                }
            ),* $(,)?
        }
    ) => {
        $(#[$smeta])*
        #[derive(Clone, Debug, PartialEq)]
        $svis struct $sname {
            $(
                #[doc = $desc]
                $(#[$fmeta])*
                pub $field: $fty,
            )*
        }

        impl ::std::default::Default for $sname {
            fn default() -> Self {
                Self {
                    $( $field: $crate::__fmi2_start!($($start)?), )*
                }
            }
        }

        impl $crate::Variables for $sname {
            fn table() -> $crate::variables::Table<Self> {
                {
                    $crate::variables::Table::from_fields(::std::vec![
                        $(
                            $crate::variables::FieldDecl {
                                field: ::std::stringify!($field),
                                name: $vname,
                                keys: $crate::__fmi2_opt!($($keys)?),
                                vr: $vr,
                                var_type: <$fty as $crate::variables::Field>::TYPE,
                                len: <$fty as $crate::variables::Field>::LEN,
                                indices: <$fty as $crate::variables::Field>::indices,
                                causality: $crate::Causality::$caus,
                                variability: $crate::Variability::$vari,
                                initial: $crate::__fmi2_initial!($($init)?),
                                has_start: $crate::__fmi2_present!($($start)?),
                                unit: $crate::__fmi2_opt!($($unit)?),
                                declared_type: $crate::__fmi2_opt!($($dtype)?),
                                description: $desc,
                                depends_on: $crate::__fmi2_opt!(
                                    $($crate::__fmi2_deps!($deps))?
                                ),
                                getter: {
                                    fn get(v: &$sname, i: usize) -> $crate::Value {
                                        $crate::variables::Field::get(&v.$field, i)
                                    }
                                    get
                                },
                                setter: {
                                    fn set(v: &mut $sname, i: usize, x: $crate::Value) -> bool {
                                        $crate::variables::Field::set(&mut v.$field, i, x)
                                    }
                                    set
                                },
                            },
                        )*
                    ])
                }
            }
        }
    };
}
