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
}
