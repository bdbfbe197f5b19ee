//! Transport delays as a history of the sensed signals.
//!
//! Each communication point's inputs are stored with their time. A delayed value at
//! time `t - d` is the stored sample at exactly that time when there is one (within
//! [`TIME_MATCH`], to absorb the rounding of the master's time grid), so a delay that is
//! a whole number of communication steps is exact; otherwise it is interpolated
//! linearly between the two samples around it. Before the first sample the history is
//! that first sample (the patient was at rest in the start posture).

use std::collections::VecDeque;

/// Two times closer than this (s) are the same communication point.
pub const TIME_MATCH: f64 = 1e-9;

/// A sample of `N` signals at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize> {
    /// Time (s).
    pub time: f64,
    /// Values.
    pub values: [f64; N],
}

/// The samples of the last `span` seconds (and one older, to interpolate from).
#[derive(Debug, Clone, PartialEq)]
pub struct History<const N: usize> {
    samples: VecDeque<Sample<N>>,
    span: f64,
}

impl<const N: usize> History<N> {
    /// A history holding `first`, that keeps what a delay up to `span` (s) needs.
    pub fn new(first: Sample<N>, span: f64) -> Self {
        let mut samples = VecDeque::new();
        samples.push_back(first);
        History { samples, span }
    }

    /// The longest delay this history serves (s).
    pub fn span(&self) -> f64 {
        self.span
    }

    /// The samples, oldest first (for saving).
    pub fn samples(&self) -> impl Iterator<Item = &Sample<N>> {
        self.samples.iter()
    }

    /// A history from saved samples (oldest first); `None` if there are none or their
    /// times do not increase.
    pub fn from_samples(samples: Vec<Sample<N>>, span: f64) -> Option<Self> {
        if samples.is_empty()
            || samples
                .windows(2)
                .any(|w| w[1].time.partial_cmp(&w[0].time) != Some(std::cmp::Ordering::Greater))
        {
            return None;
        }
        Some(History {
            samples: samples.into(),
            span,
        })
    }

    /// The newest sample.
    pub fn newest(&self) -> &Sample<N> {
        self.samples.back().expect("a history is never empty")
    }

    /// The sample before the newest, if any.
    pub fn previous(&self) -> Option<&Sample<N>> {
        let n = self.samples.len();
        (n >= 2).then(|| &self.samples[n - 2])
    }

    /// Appends a sample (a time at or before the newest replaces the samples from
    /// there on: a master that went back in time) and drops those no delay needs.
    pub fn push(&mut self, s: Sample<N>) {
        while self
            .samples
            .back()
            .is_some_and(|b| b.time >= s.time - TIME_MATCH)
        {
            self.samples.pop_back();
        }
        self.samples.push_back(s);
        // Keep the newest sample at or before `s.time - span` as the interpolation base.
        let oldest_needed = s.time - self.span - TIME_MATCH;
        while self.samples.len() >= 2 && self.samples[1].time <= oldest_needed {
            self.samples.pop_front();
        }
    }

    /// The values at time `t` (at most the newest sample's time).
    pub fn at(&self, t: f64) -> [f64; N] {
        let first = &self.samples[0];
        if t <= first.time + TIME_MATCH {
            return first.values;
        }
        // The newest sample at or before t (within TIME_MATCH), by bisection: a history
        // holds delay / step samples (100 at a 0.1 s delay and 1 ms steps), and times
        // are increasing, at least TIME_MATCH apart (`push`).
        let k = self.samples.partition_point(|s| s.time <= t + TIME_MATCH) - 1;
        let s = &self.samples[k];
        if (s.time - t).abs() <= TIME_MATCH {
            return s.values;
        }
        let Some(next) = self.samples.get(k + 1) else {
            return s.values;
        };
        let w = (t - s.time) / (next.time - s.time);
        std::array::from_fn(|i| s.values[i] + w * (next.values[i] - s.values[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(h: f64, n: usize, span: f64) -> History<1> {
        let mut hist = History::new(
            Sample {
                time: 0.0,
                values: [0.0],
            },
            span,
        );
        for k in 1..=n {
            let t = k as f64 * h;
            hist.push(Sample {
                time: t,
                values: [(k * k) as f64],
            });
        }
        hist
    }

    #[test]
    fn a_delay_of_whole_steps_returns_the_stored_sample_exactly() {
        let h = 1e-3;
        let hist = ramp(h, 500, 0.1);
        // 0.5 - 0.1 is not 0.4 in floating point; the sample of step 400 is returned.
        assert_eq!(hist.at(500.0 * h - 0.1), [160000.0]);
        assert_eq!(hist.at(500.0 * h), [250000.0]);
        // Only what the delay needs is kept.
        assert!(hist.samples().count() <= 102, "{}", hist.samples().count());
    }

    #[test]
    fn between_samples_it_interpolates_and_before_the_first_it_holds() {
        let hist = ramp(0.01, 10, 1.0);
        assert!((hist.at(0.015)[0] - 2.5).abs() < 1e-12);
        assert_eq!(hist.at(-3.0), [0.0]);
    }

    #[test]
    fn going_back_in_time_replaces_the_later_samples() {
        let mut hist = ramp(0.01, 10, 1.0);
        hist.push(Sample {
            time: 0.05,
            values: [-1.0],
        });
        assert_eq!(hist.newest().values, [-1.0]);
        assert_eq!(hist.previous().unwrap().values, [16.0]);
        assert!(History::from_samples(vec![*hist.newest(), *hist.newest()], 1.0).is_none());
    }

    /// The definition `at` implements: scanning from the newest sample back, the first
    /// one within TIME_MATCH of t is returned as it is, the first one before t is
    /// interpolated towards its successor.
    fn at_by_scan<const N: usize>(h: &History<N>, t: f64) -> [f64; N] {
        let v: Vec<_> = h.samples().copied().collect();
        if t <= v[0].time + TIME_MATCH {
            return v[0].values;
        }
        for k in (0..v.len()).rev() {
            if (v[k].time - t).abs() <= TIME_MATCH {
                return v[k].values;
            }
            if v[k].time < t {
                let Some(next) = v.get(k + 1) else {
                    return v[k].values;
                };
                let w = (t - v[k].time) / (next.time - v[k].time);
                return std::array::from_fn(|i| {
                    v[k].values[i] + w * (next.values[i] - v[k].values[i])
                });
            }
        }
        v[0].values
    }

    #[test]
    fn bisection_finds_what_the_scan_from_the_newest_finds() {
        // Uneven steps (a master's t_k+1 - t_k varies in its last bits, a variable-step
        // master more), probed at, near and between the samples and past both ends.
        let mut times = vec![0.0];
        let mut x = 0.3_f64;
        for _ in 0..300 {
            x = (x * 3.7 * (1.0 - x)).clamp(0.05, 0.95);
            times.push(times.last().unwrap() + 1e-3 * (0.2 + x));
        }
        let samples: Vec<_> = times
            .iter()
            .enumerate()
            .map(|(k, &t)| Sample {
                time: t,
                values: [t.sin(), k as f64],
            })
            .collect();
        let hist = History::from_samples(samples, 1.0).unwrap();
        let end = *times.last().unwrap();
        let mut probes = vec![-1.0, end, end + 1.0];
        for &t in &times {
            probes.extend([t, t - 5e-10, t + 5e-10, t - 2e-9, t + 2e-9, t + 1.3e-4]);
        }
        for t in probes {
            assert_eq!(hist.at(t), at_by_scan(&hist, t), "t = {t}");
        }
    }
}
