//! Values a hostile master would set, shared by the seeded FMU fuzz tests and the AFL
//! targets (`fuzz/`).

/// Zeros of both signs, small and huge magnitudes, NaN and the infinities.
pub const REALS: [f64; 12] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-3,
    0.5,
    1e308,
    -1e308,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MIN_POSITIVE,
];
