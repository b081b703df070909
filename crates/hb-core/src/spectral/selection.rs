//! Which harmonics a state carries: all, even, odd, or an explicit list.

/// The harmonics `k` (frequencies `k * omega`) kept for one state, up to the global `H`.
///
/// `k = 0` is the mean. [`HarmonicSelection::Even`] keeps the mean, [`HarmonicSelection::Odd`]
/// does not. A half-period symmetry `x(t + T/2) = -x(t)` makes a state odd, `x(t + T/2) = x(t)`
/// makes it even (the sleigh's `w` and `u`).
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum HarmonicSelection {
    /// `k = 0, 1, ..., H`.
    #[default]
    All,
    /// `k = 0, 2, 4, ... <= H`.
    Even,
    /// `k = 1, 3, 5, ... <= H`.
    Odd,
    /// An explicit list; entries above `H` are dropped, duplicates ignored.
    List(Vec<usize>),
}

impl HarmonicSelection {
    /// The kept harmonics `k <= h`, ascending and without duplicates (0 included when kept).
    pub fn resolve(&self, h: usize) -> Vec<usize> {
        let mut ks: Vec<usize> = match self {
            HarmonicSelection::All => (0..=h).collect(),
            HarmonicSelection::Even => (0..=h).step_by(2).collect(),
            HarmonicSelection::Odd => (1..=h).step_by(2).collect(),
            HarmonicSelection::List(list) => list.iter().copied().filter(|&k| k <= h).collect(),
        };
        ks.sort_unstable();
        ks.dedup();
        ks
    }

    /// Whether harmonic `k` (`0`: the mean) is kept at harmonic count `h`, without listing
    /// the kept ones (`O(1)`, or the list's length).
    pub fn keeps(&self, k: usize, h: usize) -> bool {
        k <= h
            && match self {
                HarmonicSelection::All => true,
                HarmonicSelection::Even => k % 2 == 0,
                HarmonicSelection::Odd => k % 2 == 1,
                HarmonicSelection::List(list) => list.contains(&k),
            }
    }

    /// Parses `"all"`, `"even"` or `"odd"`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "all" => Some(HarmonicSelection::All),
            "even" => Some(HarmonicSelection::Even),
            "odd" => Some(HarmonicSelection::Odd),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_each_kind() {
        assert_eq!(HarmonicSelection::All.resolve(3), vec![0, 1, 2, 3]);
        assert_eq!(HarmonicSelection::Even.resolve(5), vec![0, 2, 4]);
        assert_eq!(HarmonicSelection::Odd.resolve(5), vec![1, 3, 5]);
        assert_eq!(
            HarmonicSelection::List(vec![4, 1, 1, 9]).resolve(5),
            vec![1, 4]
        );
    }

    #[test]
    fn keeps_agrees_with_resolve() {
        let kinds = [
            HarmonicSelection::All,
            HarmonicSelection::Even,
            HarmonicSelection::Odd,
            HarmonicSelection::List(vec![4, 1, 9]),
        ];
        for sel in &kinds {
            for h in 0..7 {
                let kept = sel.resolve(h);
                for k in 0..10 {
                    assert_eq!(sel.keeps(k, h), kept.contains(&k), "{sel:?} {k} {h}");
                }
            }
        }
    }
}
