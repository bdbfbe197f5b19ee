//! Motor-unit fatigue: the three-compartment model of Xia and Frey Law (2008, J Biomech
//! 41:3046), one per muscle.
//!
//! The muscle's motor units are active (M_A), fatigued (M_F) or resting (M_R), as
//! fractions of the pool (M_A + M_F + M_R = 1). A controller C(t) recruits resting
//! units towards the target load TL (here the voluntary excitation asked of the
//! muscle) or relaxes active ones:
//!
//! ```text
//! M_A < TL, M_R > TL - M_A:  C = L_D (TL - M_A)
//! M_A < TL, M_R <= TL - M_A: C = L_D M_R
//! M_A >= TL:                 C = L_R (TL - M_A)
//! M_A' = C - F M_A,   M_R' = -C + R M_F,   M_F' = F M_A - R M_F
//! ```
//!
//! What the muscle can still give is the unfatigued fraction 1 - M_F: the voluntary
//! excitation is capped by it. With F = 0 (`fatigue_rate = 0`) nothing ever fatigues and
//! the cap stays 1, so the model changes nothing.

/// L_D = L_R = 10 1/s, the recruitment and relaxation rates of Xia and Frey Law (2008).
pub const RECRUITMENT_RATE: f64 = 10.0;

/// Largest explicit Euler substep (s): L_D h = 0.01 keeps the recruitment stable and
/// well resolved.
pub const MAX_SUBSTEP: f64 = 1e-3;

/// One muscle's compartments.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Compartments {
    /// Active fraction M_A.
    pub active: f64,
    /// Fatigued fraction M_F.
    pub fatigued: f64,
    /// Resting fraction M_R.
    pub resting: f64,
}

impl Default for Compartments {
    /// Rested: every motor unit resting.
    fn default() -> Self {
        Compartments {
            active: 0.0,
            fatigued: 0.0,
            resting: 1.0,
        }
    }
}

impl Compartments {
    /// The fraction the muscle can still recruit, 1 - M_F.
    pub fn capacity(&self) -> f64 {
        1.0 - self.fatigued
    }

    /// Checks that the fractions are in [0, 1] and sum to 1 (saved states).
    pub fn is_valid(&self) -> bool {
        let ok = |x: f64| (0.0..=1.0).contains(&x);
        ok(self.active)
            && ok(self.fatigued)
            && ok(self.resting)
            && (self.active + self.fatigued + self.resting - 1.0).abs() < 1e-9
    }

    /// Advances by `h` under the target load `target` (held), with fatigue rate `f` and
    /// recovery rate `r` (1/s), in explicit Euler substeps of at most [`MAX_SUBSTEP`].
    pub fn advance(&mut self, h: f64, target: f64, f: f64, r: f64) {
        if f == 0.0 && self.fatigued == 0.0 {
            // Nothing fatigues: the cap stays exactly 1 (and M_A does not matter).
            return;
        }
        let n = (h / MAX_SUBSTEP).ceil().max(1.0);
        let dt = h / n;
        for _ in 0..n as usize {
            let (ma, mf, mr) = (self.active, self.fatigued, self.resting);
            let c = if ma < target {
                if mr > target - ma {
                    RECRUITMENT_RATE * (target - ma)
                } else {
                    RECRUITMENT_RATE * mr
                }
            } else {
                RECRUITMENT_RATE * (target - ma)
            };
            let d_ma = c - f * ma;
            let d_mf = f * ma - r * mf;
            self.active = (ma + dt * d_ma).clamp(0.0, 1.0);
            self.fatigued = (mf + dt * d_mf).clamp(0.0, 1.0);
            // M_R closes the sum exactly, so the fractions never drift apart.
            self.resting = (1.0 - self.active - self.fatigued).max(0.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sustained_load_fatigues_and_rest_recovers() {
        // Elbow rates of Frey-Law, Looft, Heitsman 2012.
        let (f, r) = (0.00912, 0.00094);
        let mut m = Compartments::default();
        let mut t = 0.0;
        // Hold 50 % of the maximum until the unfatigued fraction no longer covers it.
        while m.capacity() > 0.5 {
            m.advance(0.01, 0.5, f, r);
            t += 0.01;
            assert!(m.is_valid(), "{m:?}");
        }
        // Endurance at 50 % MVC for the elbow is of the order of a minute or two.
        assert!((40.0..300.0).contains(&t), "endurance {t} s");
        let tired = m.fatigued;
        for _ in 0..6000 {
            m.advance(0.01, 0.0, f, r);
        }
        assert!(m.fatigued < tired && m.active < 1e-6, "{m:?}");
    }

    #[test]
    fn without_fatigue_nothing_changes() {
        let mut m = Compartments::default();
        m.advance(1.0, 0.8, 0.0, 0.00094);
        assert_eq!(m, Compartments::default());
        assert_eq!(m.capacity(), 1.0);
    }
}
