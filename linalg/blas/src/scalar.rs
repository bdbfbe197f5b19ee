//! The real scalar types the routines are generic over (`f32` and `f64`).

use core::ops::{Add, AddAssign, Mul};

/// A real floating-point scalar: what the BLAS `s` (`f32`) and `d` (`f64`) routines use.
pub trait Scalar: Copy + PartialEq + Add<Output = Self> + Mul<Output = Self> + AddAssign {
    /// Additive identity.
    const ZERO: Self;
    /// Multiplicative identity.
    const ONE: Self;
}

impl Scalar for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
}

impl Scalar for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
}
