//! A branch-free test that every value of a slice is finite, for the hot paths that check
//! what they are given (the sampled right-hand side, the values a factorisation is given).

/// Whether every value is finite: `v * 0` is `+-0` for a finite `v` and `NaN` otherwise, so
/// the bits of all the products or-ed together, less the sign, are zero exactly when every
/// value is finite (one multiplication and one `or` a value, no branch: the loop vectorises).
pub fn all_finite(values: &[f64]) -> bool {
    let bits = values.iter().fold(0u64, |m, v| m | (v * 0.0).to_bits());
    bits & !(1 << 63) == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_sees_every_value() {
        let mut v = vec![1.0; 37];
        assert!(all_finite(&v));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for k in [0, 7, 8, 36] {
                v[k] = bad;
                assert!(!all_finite(&v), "{bad} at {k}");
                v[k] = 1.0;
            }
        }
    }
}
