//! Exact percentiles of a stream that can be read again, in memory that does not grow
//! with the number of values.
//!
//! A percentile with linear interpolation needs two order statistics (ranks lo and
//! hi = lo or lo + 1). Each pass over the values narrows the 64-bit key of each (the
//! f64 mapped so that unsigned order is `f64::total_cmp` order) by one 12-bit digit: a
//! histogram of that digit over the values that share the digits found so far. Once
//! the values sharing a prefix are few (at most [`COLLECT`]) the next pass keeps
//! them and sorts them. So the result is exactly what sorting all values would give,
//! after at most six passes in all, with one histogram (32 KiB) or at most [`COLLECT`]
//! values per rank in memory, whatever their number. A sketch (t-digest, KLL) would
//! have needed one pass, but with an error bound instead of the exact order statistic,
//! and the paper's p50 and p95 must stay identical to the last digit.

/// Bits of the key fixed per pass (the first digit is the sign and the exponent).
const DIGIT: u32 = 12;
/// At most this many values with the same prefix are kept and sorted instead of
/// another histogram pass (as much memory as a histogram).
pub const COLLECT: u64 = 1 << DIGIT;

/// The width of the digit after the first `bits` bits (the last one is shorter).
fn width(bits: u32) -> u32 {
    DIGIT.min(64 - bits)
}

/// `f64` to an unsigned key ordered as [`f64::total_cmp`].
fn key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// The inverse of [`key`].
fn value(k: u64) -> f64 {
    if k >> 63 == 1 {
        f64::from_bits(k & !(1 << 63))
    } else {
        f64::from_bits(!k)
    }
}

/// Where one order statistic is, between passes.
#[derive(Debug)]
enum Rank {
    /// Found.
    Known(u64),
    /// Among the keys whose first `bits` bits are those of `prefix`, the one of rank
    /// `rank` (0-based); counting the next digit's values.
    Counting {
        prefix: u64,
        bits: u32,
        rank: u64,
        hist: Vec<u64>,
    },
    /// As `Counting`, but few enough: keeping them.
    Keeping {
        prefix: u64,
        bits: u32,
        rank: u64,
        keys: Vec<u64>,
    },
}

impl Rank {
    /// The rank among keys with `prefix` (its first `bits` bits), given the histogram
    /// of their next digit; `None` if there are not that many (the values changed
    /// between passes).
    fn descend(prefix: u64, bits: u32, rank: u64, hist: &[u64]) -> Option<Self> {
        let mut below = 0;
        for (digit, &n) in hist.iter().enumerate() {
            if rank < below + n {
                let bits = bits + width(bits);
                let prefix = prefix | (digit as u64) << (64 - bits);
                let rank = rank - below;
                return Some(if bits == 64 {
                    Rank::Known(prefix)
                } else if n <= COLLECT {
                    Rank::Keeping {
                        prefix,
                        bits,
                        rank,
                        keys: Vec::with_capacity(n as usize),
                    }
                } else {
                    Rank::Counting {
                        prefix,
                        bits,
                        rank,
                        hist: vec![0; 1 << width(bits)],
                    }
                });
            }
            below += n;
        }
        None
    }

    fn push(&mut self, k: u64) {
        let shares =
            |prefix: u64, bits: u32| bits == 0 || k >> (64 - bits) == prefix >> (64 - bits);
        match self {
            Rank::Known(_) => {}
            Rank::Counting {
                prefix, bits, hist, ..
            } => {
                if shares(*prefix, *bits) {
                    hist[digit(k, *bits)] += 1;
                }
            }
            Rank::Keeping {
                prefix, bits, keys, ..
            } => {
                if shares(*prefix, *bits) {
                    keys.push(k);
                }
            }
        }
    }

    fn end_pass(&mut self) -> Result<(), Changed> {
        let next = match std::mem::replace(self, Rank::Known(0)) {
            Rank::Counting {
                prefix,
                bits,
                rank,
                hist,
            } => Rank::descend(prefix, bits, rank, &hist),
            Rank::Keeping { rank, mut keys, .. } => {
                keys.sort_unstable();
                keys.get(rank as usize).map(|&k| Rank::Known(k))
            }
            known => Some(known),
        };
        *self = next.ok_or(Changed)?;
        Ok(())
    }
}

/// The digit of `k` after its first `bits` bits.
fn digit(k: u64, bits: u32) -> usize {
    ((k << bits) >> (64 - width(bits))) as usize
}

/// A pass gave other values than the first (fewer with some prefix than counted).
#[derive(Debug, PartialEq, Eq)]
pub struct Changed;

/// The p-th percentile (linear interpolation between order statistics, as
/// [`super::percentile`]) of values given again on every pass.
#[derive(Debug)]
pub struct Percentile {
    p: f64,
    stage: Stage,
}

#[derive(Debug)]
enum Stage {
    /// First pass: the number of values and the histogram of their first digit.
    First { hist: Vec<u64> },
    /// The two order statistics, the position between them.
    Ranks {
        lo: Rank,
        hi: Rank,
        pos: f64,
        lo_rank: u64,
    },
    /// No values.
    Empty,
}

impl Percentile {
    /// The p-th percentile, p in [0, 100] (clamped).
    pub fn new(p: f64) -> Self {
        Self {
            p,
            stage: Stage::First {
                hist: vec![0; 1 << DIGIT],
            },
        }
    }

    /// A value of the current pass (every pass must give the same values).
    pub fn push(&mut self, x: f64) {
        let k = key(x);
        match &mut self.stage {
            Stage::First { hist } => hist[digit(k, 0)] += 1,
            Stage::Ranks { lo, hi, .. } => {
                lo.push(k);
                hi.push(k);
            }
            Stage::Empty => {}
        }
    }

    /// Ends a pass; true when the result is known (see [`Percentile::result`]).
    pub fn end_pass(&mut self) -> Result<bool, Changed> {
        match &mut self.stage {
            Stage::First { hist } => {
                let n: u64 = hist.iter().sum();
                if n == 0 {
                    self.stage = Stage::Empty;
                } else {
                    let pos = (self.p / 100.0).clamp(0.0, 1.0) * (n - 1) as f64;
                    let (lo, hi) = (pos.floor() as u64, pos.ceil() as u64);
                    self.stage = Stage::Ranks {
                        lo: Rank::descend(0, 0, lo, hist).ok_or(Changed)?,
                        hi: Rank::descend(0, 0, hi, hist).ok_or(Changed)?,
                        pos,
                        lo_rank: lo,
                    };
                }
            }
            Stage::Ranks { lo, hi, .. } => {
                lo.end_pass()?;
                hi.end_pass()?;
            }
            Stage::Empty => {}
        }
        Ok(self.result().is_some())
    }

    /// `Some(None)` for no values, `Some(Some(p-th percentile))` once both order
    /// statistics are found, `None` while another pass is needed.
    pub fn result(&self) -> Option<Option<f64>> {
        match &self.stage {
            Stage::Empty => Some(None),
            Stage::Ranks {
                lo: Rank::Known(a),
                hi: Rank::Known(b),
                pos,
                lo_rank,
            } => {
                let (a, b) = (value(*a), value(*b));
                Some(Some(a + (pos - *lo_rank as f64) * (b - a)))
            }
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs passes over `values` until the result is known; returns it and the passes.
    fn select(values: &[f64], p: f64) -> (Option<f64>, usize) {
        let mut sel = Percentile::new(p);
        let mut passes = 0;
        loop {
            values.iter().for_each(|&x| sel.push(x));
            passes += 1;
            if sel.end_pass().unwrap() {
                return (sel.result().unwrap(), passes);
            }
        }
    }

    #[test]
    fn keys_keep_the_total_order() {
        let xs = [
            f64::NEG_INFINITY,
            -1e300,
            -1.0,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            1e-310,
            1.0,
            2.5,
            f64::INFINITY,
            f64::NAN,
        ];
        for w in xs.windows(2) {
            assert!(key(w[0]) < key(w[1]), "{} {}", w[0], w[1]);
        }
        for x in xs {
            assert_eq!(value(key(x)).to_bits(), x.to_bits());
        }
    }

    #[test]
    fn equals_sorting_for_every_percentile_and_shape() {
        // A deterministic pseudo-random sequence (xorshift), with many repeats and a
        // wide spread of exponents, long enough that prefixes hold more than COLLECT.
        let mut s = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let n = 20 * COLLECT as usize;
        let spread: Vec<f64> = (0..n)
            .map(|_| (next() % 1_000_000) as f64 * 10f64.powi((next() % 9) as i32 - 6))
            .collect();
        let narrow: Vec<f64> = (0..n).map(|_| 1.0 + (next() % 50) as f64 * 1e-15).collect();
        let ramp: Vec<f64> = (0..n).map(|i| i as f64).collect();
        for values in [&spread, &narrow, &ramp, &vec![7.0], &vec![3.0, 1.0]] {
            for p in [0.0, 25.0, 50.0, 95.0, 100.0] {
                let mut sorted = values.to_vec();
                let want = crate::metrics::percentile(&mut sorted, p);
                let (got, passes) = select(values, p);
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "p {p}");
                assert!(passes <= 6, "{passes} passes");
            }
        }
        assert_eq!(select(&[], 50.0), (None, 1));
    }

    #[test]
    fn values_that_change_between_passes_are_an_error_not_a_panic() {
        let mut sel = Percentile::new(50.0);
        (0..10_000).for_each(|i| sel.push(i as f64));
        assert_eq!(sel.end_pass(), Ok(false));
        sel.push(1.0);
        assert_eq!(sel.end_pass(), Err(Changed));
    }
}
