//! The GUID: a fingerprint of the model's interface, derived from its variable table, so
//! it changes whenever a variable, value reference, type, causality, variability,
//! initial, start value or unit changes, and never otherwise.

use crate::model::Model;
use crate::variables::{Table, Variables};

/// 64-bit FNV-1a over `bytes`, starting from `seed`.
fn fnv1a(seed: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(seed, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The text the GUID is a hash of: one line per variable, plus the model's identity.
pub fn fingerprint<M: Model>() -> String {
    fingerprint_of::<M>(&M::Variables::table())
}

fn fingerprint_of<M: Model>(table: &Table<M::Variables>) -> String {
    let info = M::info();
    let defaults = M::Variables::default();
    let mut s = format!("{}\n{}\n", info.model_name, info.model_identifier);
    for v in table.variables() {
        let start = if v.has_start {
            v.get(&defaults).to_string()
        } else {
            String::new()
        };
        s.push_str(&format!(
            "{}|{}|{}|{}|{}|{}|{}|{}|{}\n",
            v.vr,
            v.name,
            v.var_type.name(),
            v.causality.name(),
            v.variability.name(),
            v.initial().map_or("", |i| i.name()),
            start,
            v.unit.unwrap_or(""),
            v.declared_type.unwrap_or(""),
        ));
    }
    s
}

/// The GUID of model `M`, formatted as `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
pub fn guid<M: Model>() -> String {
    guid_of::<M>(&M::Variables::table())
}

/// The GUID of model `M` from a table already built.
pub fn guid_of<M: Model>(table: &Table<M::Variables>) -> String {
    let text = fingerprint_of::<M>(table);
    // Two independent 64-bit FNV-1a hashes (different offset bases) make 128 bits.
    let a = fnv1a(0xcbf2_9ce4_8422_2325, text.as_bytes());
    let b = fnv1a(0x6c62_272e_07bb_0142, text.as_bytes());
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}
