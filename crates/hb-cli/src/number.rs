//! Numbers for people: the shortest decimal that reads back to the same `f64`, in exponent
//! form outside `[1e-4, 1e6)`, so that a frequency of `1e300` prints as `1e300` and not as
//! three hundred digits. For tables and messages; CSV and JSON keep their own round-trip forms.

/// `v` as the shortest round-trip decimal, in exponent form when its magnitude is below
/// `1e-4` or at least `1e6` (`1e13`, `2.5e-7`, `0.01`, `14285.7`).
pub fn exact(v: f64) -> String {
    hb_core::error::decimal_below(v, 1e6)
}

#[cfg(test)]
mod tests {
    use super::exact;

    #[test]
    fn huge_and_tiny_magnitudes_are_short_and_exact() {
        assert_eq!(exact(1e300), "1e300");
        assert_eq!(exact(1e13), "1e13");
        assert_eq!(exact(-1e-300), "-1e-300");
        assert_eq!(exact(0.01), "0.01");
        assert_eq!(exact(14285.7), "14285.7");
        assert_eq!(exact(0.0), "0");
        assert_eq!(exact(f64::INFINITY), "inf");
        // Shortest round trip: the digits read back to the same number.
        for v in [1.0 / 3.0, 6.02214076e23, 1e-123 / 7.0] {
            assert_eq!(exact(v).parse::<f64>(), Ok(v));
        }
    }
}
