//! The spectral basis: which harmonics each state keeps, where its coefficients live in the
//! unknown vector, and how many time samples the FFT collocation uses.
//!
//! # Coefficient layout
//! The unknown vector `X` is state-major. State `i` owns the contiguous range
//! `offset_i .. offset_i + len_i` holding, in order,
//! `[mean (if k = 0 is kept), cos_k1, sin_k1, cos_k2, sin_k2, ...]` for its kept `k >= 1`
//! in ascending order, so that
//! `x_i(tau) = mean_i + sum_k (cos_ik cos(k tau) + sin_ik sin(k tau))`, `tau = omega t`.
//!
//! # Sample count
//! A product of degree `d` of signals band-limited to `H` contains harmonics up to `d H`.
//! Sampled at `N` points, harmonic `m` aliases onto `N - m`; the Galerkin projection onto
//! `k <= H` is exact when `d H < N - H`, i.e. `N >= (d + 1) H + 1`. The default is that bound
//! (with `d = 3` for systems that are not polynomial, and never fewer than `2 H + 1` or 8
//! samples), rounded up to the next `2^a 3^b 5^c`, a size the FFT handles fastest.

use crate::error::HbError;
use crate::spectral::selection::HarmonicSelection;

/// The largest harmonic count accepted.
pub const MAX_HARMONICS: usize = 100_000;

/// The largest sample count accepted, given or by default (`2^24`: 128 MiB per sampled
/// signal; 16 alias-free samples per harmonic at [`MAX_HARMONICS`] for degrees up to 15).
/// Whether a problem within the bounds fits in memory is for [`crate::resources`] to say.
pub const MAX_SAMPLES: usize = 1 << 24;

/// The basis of one state.
#[derive(Clone, Debug, PartialEq)]
pub struct StateBasis {
    /// Whether the mean (`k = 0`) is kept.
    pub has_mean: bool,
    /// The kept harmonics `k >= 1`, ascending.
    pub harmonics: Vec<usize>,
    /// The index of this state's first coefficient in `X`.
    pub offset: usize,
}

impl StateBasis {
    /// The number of real coefficients of this state.
    pub fn len(&self) -> usize {
        usize::from(self.has_mean) + 2 * self.harmonics.len()
    }

    /// Whether the state keeps no coefficient at all.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The local index of `cos_k` (and `sin_k` is the next one) for the `m`-th kept harmonic.
    pub fn cos_index(&self, m: usize) -> usize {
        usize::from(self.has_mean) + 2 * m
    }

    /// The local index of a coefficient, if this state keeps it.
    pub fn index(&self, c: Coefficient) -> Option<usize> {
        match c {
            Coefficient::Mean => self.has_mean.then_some(0),
            Coefficient::Cos(k) | Coefficient::Sin(k) => {
                let m = self.harmonics.iter().position(|&q| q == k)?;
                let a = self.cos_index(m);
                Some(if matches!(c, Coefficient::Sin(_)) {
                    a + 1
                } else {
                    a
                })
            }
        }
    }

    /// The kind (mean, cos k or sin k) of local coefficient `a`.
    pub fn describe(&self, a: usize) -> Coefficient {
        if self.has_mean && a == 0 {
            return Coefficient::Mean;
        }
        let r = a - usize::from(self.has_mean);
        let k = self.harmonics[r / 2];
        if r % 2 == 0 {
            Coefficient::Cos(k)
        } else {
            Coefficient::Sin(k)
        }
    }
}

/// The meaning of one real coefficient.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coefficient {
    /// The mean (`k = 0`).
    Mean,
    /// The cosine coefficient of harmonic `k`.
    Cos(usize),
    /// The sine coefficient of harmonic `k`.
    Sin(usize),
}

/// Why a [`SpectralBasis`] cannot be built. Each case names the value at fault.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum BasisError {
    /// The harmonic count is 0 or above [`MAX_HARMONICS`].
    #[error("the harmonic count H must be between 1 and {MAX_HARMONICS}, got {h}")]
    Harmonics {
        /// The harmonic count given.
        h: usize,
    },
    /// Fewer samples than `2H + 1`, which cannot resolve harmonic `H`.
    #[error("{samples} samples cannot resolve H = {h}: at least 2H + 1 = {} are needed", 2 * h + 1)]
    TooFewSamples {
        /// The sample count given.
        samples: usize,
        /// The harmonic count.
        h: usize,
    },
    /// More samples than [`MAX_SAMPLES`], given or by default.
    #[error(
        "{samples} samples per period for H = {h} are above the limit of {MAX_SAMPLES}{}",
        if *by_default { " (the default for the polynomial degree of the system: set fewer samples)" } else { "" }
    )]
    TooManySamples {
        /// The sample count, given or by default.
        samples: usize,
        /// The harmonic count.
        h: usize,
        /// Whether the count is the default for the system's polynomial degree.
        by_default: bool,
    },
    /// A listed harmonic index is above [`MAX_HARMONICS`].
    #[error("harmonic index {k} of state {state} is above the limit {MAX_HARMONICS}")]
    IndexAboveLimit {
        /// The state (0-based) whose list holds it.
        state: usize,
        /// The index listed.
        k: usize,
    },
    /// A state's selection keeps no harmonic at this `H` (an empty list, or one whose entries
    /// are all above `H`): the state would be pinned to zero without a word.
    #[error("the harmonic selection of state {state} keeps no harmonic at H = {h}")]
    EmptyState {
        /// The state (0-based).
        state: usize,
        /// The harmonic count.
        h: usize,
    },
}

/// The spectral basis of a whole system.
#[derive(Clone, Debug, PartialEq)]
pub struct SpectralBasis {
    harmonics: usize,
    samples: usize,
    states: Vec<StateBasis>,
    len: usize,
}

impl SpectralBasis {
    /// A basis with `h` harmonics, the given per-state selections and `samples` time samples
    /// (`None`: the alias-free default for polynomial degree `degree`, see the module docs).
    ///
    /// Errors: [`HbError::InvalidInput`] with the message of the [`BasisError`] that
    /// [`SpectralBasis::build`] returns.
    pub fn new(
        h: usize,
        selections: &[HarmonicSelection],
        degree: Option<u32>,
        samples: Option<usize>,
    ) -> Result<Self, HbError> {
        Self::build(h, selections, degree, samples)
            .map_err(|e| HbError::InvalidInput(e.to_string()))
    }

    /// The checks of [`SpectralBasis::build`] without building anything (no allocation):
    /// the sample count the basis would have, or why it cannot be built. A front end can
    /// check a discretisation before estimating its memory.
    pub fn check(
        h: usize,
        selections: &[HarmonicSelection],
        degree: Option<u32>,
        samples: Option<usize>,
    ) -> Result<usize, BasisError> {
        if h == 0 || h > MAX_HARMONICS {
            return Err(BasisError::Harmonics { h });
        }
        let samples = match samples {
            Some(n) if n < 2 * h + 1 => return Err(BasisError::TooFewSamples { samples: n, h }),
            Some(n) if n > MAX_SAMPLES => {
                return Err(BasisError::TooManySamples {
                    samples: n,
                    h,
                    by_default: false,
                })
            }
            Some(n) => n,
            None => {
                let n = default_samples(h, degree);
                if n > MAX_SAMPLES {
                    return Err(BasisError::TooManySamples {
                        samples: n,
                        h,
                        by_default: true,
                    });
                }
                n
            }
        };
        for (state, sel) in selections.iter().enumerate() {
            if let HarmonicSelection::List(ks) = sel {
                if let Some(&k) = ks.iter().find(|&&k| k > MAX_HARMONICS) {
                    return Err(BasisError::IndexAboveLimit { state, k });
                }
                // "all", "even" and "odd" keep something at every H >= 1.
                if !ks.iter().any(|&k| k <= h) {
                    return Err(BasisError::EmptyState { state, h });
                }
            }
        }
        Ok(samples)
    }

    /// [`SpectralBasis::new`] with the reason for a refusal as a [`BasisError`], which names
    /// the value at fault (the harmonic count, the sample count, or the selection of one
    /// state), so that a front end that read the values from a file can point at the one to
    /// change.
    ///
    /// ```
    /// use hb_core::spectral::basis::{BasisError, SpectralBasis};
    /// use hb_core::HarmonicSelection;
    ///
    /// // Only harmonics above H = 3 are listed for the second state: it would keep nothing.
    /// let sel = [HarmonicSelection::All, HarmonicSelection::List(vec![5, 7])];
    /// let err = SpectralBasis::build(3, &sel, Some(3), None).unwrap_err();
    /// assert_eq!(err, BasisError::EmptyState { state: 1, h: 3 });
    /// ```
    pub fn build(
        h: usize,
        selections: &[HarmonicSelection],
        degree: Option<u32>,
        samples: Option<usize>,
    ) -> Result<Self, BasisError> {
        let samples = Self::check(h, selections, degree, samples)?;
        let mut states = Vec::with_capacity(selections.len());
        let mut offset = 0;
        for sel in selections {
            let ks = sel.resolve(h);
            let has_mean = ks.first() == Some(&0);
            let harmonics: Vec<usize> = ks.into_iter().filter(|&k| k > 0).collect();
            let s = StateBasis {
                has_mean,
                harmonics,
                offset,
            };
            offset += s.len();
            states.push(s);
        }
        Ok(Self {
            harmonics: h,
            samples,
            states,
            len: offset,
        })
    }

    /// The highest harmonic index `H`.
    pub fn harmonics(&self) -> usize {
        self.harmonics
    }

    /// The number of time samples per period `N`.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The per-state bases.
    pub fn states(&self) -> &[StateBasis] {
        &self.states
    }

    /// The basis of state `i`.
    pub fn state(&self, i: usize) -> &StateBasis {
        &self.states[i]
    }

    /// The total number of real coefficients (the length of `X`).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the basis holds no coefficient.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Writes `D x`, the derivative with respect to `tau` of the coefficients `x`, into `out`:
    /// `cos_k <- k sin_k`, `sin_k <- -k cos_k`, `mean <- 0`.
    pub fn differentiate(&self, x: &[f64], out: &mut [f64]) {
        for sb in &self.states {
            if sb.has_mean {
                out[sb.offset] = 0.0;
            }
            for (m, &k) in sb.harmonics.iter().enumerate() {
                let a = sb.offset + sb.cos_index(m);
                let kf = k as f64;
                out[a] = kf * x[a + 1];
                out[a + 1] = -kf * x[a];
            }
        }
    }

    /// The normalised times `tau_j = 2 pi j / N` of the samples.
    pub fn tau(&self, j: usize) -> f64 {
        2.0 * std::f64::consts::PI * j as f64 / self.samples as f64
    }
}

/// The default, alias-free sample count for `h` harmonics and polynomial degree `degree`
/// (`None`: treated as cubic). See the module docs for the rule.
pub fn default_samples(h: usize, degree: Option<u32>) -> usize {
    let d = degree.unwrap_or(3).max(1) as usize;
    let need = (d.saturating_add(1).saturating_mul(h).saturating_add(1))
        .max(h.saturating_mul(2).saturating_add(1))
        .max(8);
    next_fast_size(need)
}

/// The smallest `n >= m` of the form `2^a 3^b 5^c` (`m` itself when that is beyond
/// `usize`). Enumerates the products of powers of 3 and 5 up to the answer and doubles each
/// up to `m`: `O(log^3 m)` steps whatever `m` is (5-smooth numbers are sparse: near `10^14`
/// they are some `10^10` apart, too far to search one by one).
pub fn next_fast_size(m: usize) -> usize {
    let m = m.max(1) as u128;
    // A power of two at least m: an upper bound of the answer.
    let mut best = m.next_power_of_two();
    let mut p5: u128 = 1;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut n = p35;
            while n < m {
                n *= 2;
            }
            best = best.min(n);
            p35 *= 3;
        }
        p5 *= 5;
    }
    usize::try_from(best).unwrap_or(m as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_rule() {
        // cubic, H = 5: 4H + 1 = 21 -> 24
        assert_eq!(default_samples(5, Some(3)), 24);
        // quadratic, H = 2: 3H + 1 = 7 -> floor 8
        assert_eq!(default_samples(2, Some(2)), 8);
        assert_eq!(next_fast_size(257), 270);
        assert_eq!(next_fast_size(1025), 1080);
        // Against a search one by one where that is quick.
        let smooth = |mut n: usize| {
            for p in [2, 3, 5] {
                while n % p == 0 {
                    n /= p;
                }
            }
            n == 1
        };
        for m in 0..5000 {
            let n = next_fast_size(m);
            assert!(n >= m.max(1) && smooth(n), "{m} -> {n}");
            assert!((m.max(1)..n).all(|k| !smooth(k)), "{m} -> {n}");
        }
        // Huge arguments take a few steps, not a search through billions.
        assert_eq!(next_fast_size(1 << 62), 1 << 62);
        let n = next_fast_size((1 << 62) + 1);
        assert!(n > 1 << 62 && n <= 1 << 63 && smooth(n), "{n}");
        assert_eq!(next_fast_size(usize::MAX), usize::MAX);
    }

    #[test]
    fn layout() {
        let b = SpectralBasis::new(
            3,
            &[HarmonicSelection::Even, HarmonicSelection::Odd],
            Some(2),
            None,
        )
        .unwrap();
        assert_eq!(b.state(0).len(), 3); // mean, cos2, sin2
        assert_eq!(b.state(1).len(), 4); // cos1 sin1 cos3 sin3
        assert_eq!(b.state(1).offset, 3);
        assert_eq!(b.len(), 7);
        assert_eq!(b.state(1).describe(3), Coefficient::Sin(3));
        assert!(SpectralBasis::new(3, &[HarmonicSelection::All], None, Some(6)).is_err());
    }

    #[test]
    fn sample_counts_are_bounded() {
        let all = [HarmonicSelection::All];
        assert!(SpectralBasis::new(3, &all, None, Some(MAX_SAMPLES)).is_ok());
        assert!(SpectralBasis::new(3, &all, None, Some(MAX_SAMPLES + 1)).is_err());
        assert!(SpectralBasis::new(3, &all, None, Some(usize::MAX)).is_err());
        // A huge polynomial degree makes a huge default: refused, not overflowed.
        assert!(SpectralBasis::new(MAX_HARMONICS, &all, Some(u32::MAX), None).is_err());
        assert_eq!(default_samples(usize::MAX, Some(u32::MAX)), usize::MAX);
        assert!(SpectralBasis::new(MAX_HARMONICS, &all, Some(3), None).is_ok());
    }
}
