//! The variable table: names, value references, accessors, and the rule checks.
use fmi2_slave::example::OscillatorVars;
use fmi2_slave::variables::{concat_deps, Dep};
use fmi2_slave::{Causality, Initial, Value, VarType, Variability, Variables};

#[test]
fn declaration_gives_struct_defaults_and_table() {
    let d = OscillatorVars::default();
    assert_eq!(d.stiffness, 4.0);
    assert_eq!(d.feedback, [0.0, 0.0]);
    assert!(d.damped);
    assert_eq!(d.x, 0.0, "no start: Default::default()");
    let t = OscillatorVars::table();
    t.check().expect("example table is valid");
    let k2 = t.by_vr(4).unwrap();
    assert_eq!(k2.name, "K[2]");
    assert_eq!(k2.field, "feedback");
    assert_eq!(k2.element, 1);
    assert_eq!(k2.causality, Causality::Parameter);
    assert_eq!(k2.variability, Variability::Tunable);
    assert_eq!(k2.initial(), Some(Initial::Exact));
    let x = t.by_name("body.x").unwrap();
    assert_eq!(x.initial(), Some(Initial::Calculated));
    assert_eq!(x.unit, Some("m"));
    assert_eq!(t.by_name("steps").unwrap().var_type, VarType::Integer);
    assert_eq!(t.by_name("status").unwrap().var_type, VarType::String);
    assert!(t.by_vr(99).is_none());
    assert_eq!(t.of_field("feedback").count(), 2);
}

#[test]
fn accessors_read_and_write_the_right_field_and_element() {
    let t = OscillatorVars::table();
    let mut v = OscillatorVars::default();
    let k2 = t.by_name("K[2]").unwrap();
    assert!(k2.set(&mut v, Value::Real(-13.4)));
    assert_eq!(v.feedback, [0.0, -13.4]);
    assert_eq!(k2.get(&v), Value::Real(-13.4));
    assert!(!k2.set(&mut v, Value::Integer(3)), "type mismatch refused");
    assert_eq!(v.feedback, [0.0, -13.4]);
    let damped = t.by_name("damped").unwrap();
    assert!(damped.set(&mut v, Value::Boolean(false)));
    assert!(!v.damped);
}

fmi2_slave::variables! {
    /// A table breaking the rules in every way the check knows.
    pub struct BadVars {
        a: f64 {
            vr: 0, name: "a", causality: Parameter, variability: Continuous,
            start: 1.0, description: "parameter that is continuous",
        },
        b: f64 {
            vr: 0, name: "b", causality: Input, variability: Continuous,
            description: "input without start, duplicate vr",
        },
        c: f64 {
            vr: 2, name: "a", causality: Output, variability: Continuous,
            start: 1.0, unit: "furlong", description: "duplicate name, calculated with start, unknown unit",
        },
        d: i32 {
            vr: 3, name: "d", causality: Output, variability: Continuous,
            description: "continuous Integer", depends_on: [nothing],
        },
        e: f64 {
            vr: 4, name: "e", causality: Parameter, variability: Fixed, initial: Calculated,
            start: 0.0, description: "parameter with initial calculated",
        },
        m: [[f64; 2]; 3] {
            vr: 10, name: "L", causality: Parameter, variability: Tunable,
            start: [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]], description: "a matrix",
        },
    }
}

#[test]
fn rule_violations_are_all_reported() {
    let problems = BadVars::table().check().unwrap_err();
    let all = problems.join("\n");
    for needle in [
        "value reference 0 is used twice",
        "variable a (value reference 0): a parameter must be fixed or tunable, not continuous",
        "variable b (value reference 0): needs a start value",
        "variable a (value reference 2): name used twice",
        "variable a (value reference 2): must not have a start value",
        "unit \"furlong\" is not known",
        "variable d (value reference 3): only Real variables can be continuous",
        "depends_on names unknown field \"nothing\"",
        "initial=\"calculated\" is not allowed for causality parameter",
    ] {
        assert!(all.contains(needle), "missing {needle:?} in:\n{all}");
    }
}

#[test]
fn matrices_are_row_major_with_two_indices() {
    let t = BadVars::table();
    let names: Vec<&str> = t.of_field("m").map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        ["L[1,1]", "L[1,2]", "L[2,1]", "L[2,2]", "L[3,1]", "L[3,2]"]
    );
    let l32 = t.by_name("L[3,2]").unwrap();
    assert_eq!(l32.vr, 15);
    assert_eq!(l32.get(&BadVars::default()), Value::Real(6.0));
}

#[test]
fn guid_follows_the_interface() {
    use fmi2_slave::example::Oscillator;
    let g = fmi2_slave::guid::<Oscillator>();
    assert_eq!(g, fmi2_slave::guid::<Oscillator>());
    assert_eq!(g.len(), 38);
    assert!(g.starts_with('{') && g.ends_with('}'));
    let fp = fmi2_slave::guid::fingerprint::<Oscillator>();
    assert!(
        fp.contains("4|K[2]|Real|parameter|tunable|exact|0.0||"),
        "{fp}"
    );
}

fmi2_slave::variables! {
    /// Value references far apart: the table bisects instead of a direct index.
    pub struct SparseVars {
        a: f64 {
            vr: 7, name: "a", causality: Parameter, variability: Fixed,
            start: 1.0, description: "First",
        },
        b: [f64; 2] {
            vr: 4_000_000_000, name: "b", causality: Parameter, variability: Tunable,
            start: [2.0, 3.0], description: "Far away",
        },
    }
}

#[test]
fn lookups_agree_with_a_scan_for_compact_and_sparse_references() {
    fn agree<V: Variables>(t: &fmi2_slave::variables::Table<V>, probes: &[u32]) {
        for &vr in probes {
            let scan = t.variables().iter().position(|v| v.vr == vr);
            assert_eq!(t.position(vr), scan, "vr {vr}");
            assert_eq!(t.by_vr(vr).map(|v| v.vr), scan.map(|_| vr));
        }
    }
    let compact = OscillatorVars::table();
    let all: Vec<u32> = (0..=compact.variables().last().unwrap().vr + 3).collect();
    agree(&compact, &[&all[..], &[u32::MAX, 1 << 20]].concat());
    let sparse = SparseVars::table();
    sparse.check().expect("sparse table is valid");
    agree(
        &sparse,
        &[
            0,
            6,
            7,
            8,
            3_999_999_999,
            4_000_000_000,
            4_000_000_001,
            4_000_000_002,
            u32::MAX,
        ],
    );
    assert_eq!(sparse.by_vr(4_000_000_001).unwrap().name, "b[2]");
    // duplicates are still reported
    assert!(BadVars::table()
        .check()
        .unwrap_err()
        .iter()
        .any(|p| p.contains("value reference 0 is used twice")));
}

const SIDES: [&str; 2] = ["left", "right"];

/// A named dependency set, built from two lists (as a model extends a shared set).
const SIDE_INPUTS: [Dep; 2] = concat_deps(&fmi2_slave::deps![gain], &fmi2_slave::deps![push[i]]);

fmi2_slave::variables! {
    /// A keyed array and per-element dependencies.
    pub struct KeyedVars {
        push: [f64; 2] {
            vr: 0, name: "push", keys: &SIDES, causality: Input, variability: Continuous,
            start: [0.0; 2], description: "Push on the {key} side",
        },
        gain: f64 {
            vr: 2, name: "gain", causality: Parameter, variability: Fixed,
            start: 1.0, description: "Common gain",
        },
        force: [f64; 2] {
            vr: 3, name: "force", keys: &SIDES, causality: Output, variability: Continuous,
            description: "Force on the {key} side", depends_on: [gain, push[i]],
        },
        total: f64 {
            vr: 5, name: "total", causality: Output, variability: Continuous,
            description: "Sum of both forces", depends_on: [push],
        },
        scaled: [f64; 2] {
            vr: 6, name: "scaled", keys: &SIDES, causality: Output, variability: Continuous,
            description: "Scaled force on the {key} side", depends_on: SIDE_INPUTS,
        },
    }
}

fmi2_slave::variables! {
    /// Keys that do not fit their field.
    pub struct MiskeyedVars {
        three: [f64; 3] {
            vr: 0, name: "three", keys: &SIDES, causality: Input, variability: Continuous,
            start: [0.0; 3], description: "Three elements, two keys",
        },
        grid: [[f64; 2]; 2] {
            vr: 3, name: "grid", keys: &SIDES, causality: Local, variability: Continuous,
            description: "Two-dimensional",
        },
        one: f64 {
            vr: 7, name: "one", causality: Output, variability: Continuous,
            description: "A scalar cannot take the element at its position", depends_on: [three[i]],
        },
    }
}

#[test]
fn keyed_arrays_name_elements_by_key_and_depend_element_by_element() {
    let t = KeyedVars::table();
    t.check().expect("keyed table is valid");
    let names: Vec<&str> = t.variables().iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "push.left",
            "push.right",
            "gain",
            "force.left",
            "force.right",
            "total",
            "scaled.left",
            "scaled.right"
        ]
    );
    assert_eq!(
        t.by_name("force.right").unwrap().description,
        "Force on the right side"
    );
    let v = |n: &str| t.by_name(n).unwrap();
    assert_eq!(
        v("force.left").depends_on_variable(v("push.left")),
        Some(true)
    );
    assert_eq!(
        v("force.left").depends_on_variable(v("push.right")),
        Some(false)
    );
    assert_eq!(v("force.right").depends_on_variable(v("gain")), Some(true));
    assert_eq!(v("total").depends_on_variable(v("push.right")), Some(true));
    assert_eq!(v("push.left").depends_on_variable(v("gain")), None);
    // A named set means what the same list written in place means.
    for (other, want) in [("gain", true), ("push.right", true), ("push.left", false)] {
        assert_eq!(
            v("scaled.right").depends_on_variable(v(other)),
            Some(want),
            "{other}"
        );
    }
}

#[test]
fn keys_that_do_not_fit_their_field_are_refused() {
    let problems = MiskeyedVars::table().check().unwrap_err();
    let has = |s: &str| problems.iter().any(|p| p.contains(s));
    assert!(has("field three: 2 keys for 3 elements"), "{problems:?}");
    assert!(has("field grid: 2 keys for 4 elements"), "{problems:?}");
    assert!(
        has("depends_on three[i] needs a field of as many elements as one"),
        "{problems:?}"
    );
}
