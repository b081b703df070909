//! The polynomial degree of an equation in the states, by symbolic differentiation.
//!
//! `f` is a polynomial of total degree `<= d` in the states iff all its partial derivatives of
//! order `d + 1` by states vanish identically. Parameters and `t` are coefficients, so
//! `F*cos(Omega*t)` has degree 0. "Identically zero" is exmex's simplified derivative printing
//! as `0.0`; exmex does not collect like terms, so an unnoticed cancellation can only raise
//! the reported degree (more samples, never aliasing).
//!
//! Two passes keep the work small: first the pure derivatives `d^k f / dx_j^k` per state (a
//! non-polynomial such as `sin(x)` fails here after [`MAX_DEGREE`]` + 1` steps, without the
//! combinatorics of mixed derivatives); then all mixed derivatives level by level, one per
//! multiset of states (derivatives commute).

use super::compiled::derivative;
use super::dialect::Expr;
use exmex::Express;

/// Degrees above this are reported as "not a polynomial".
pub(super) const MAX_DEGREE: u32 = 8;

/// The most derivatives one degree computation may take before giving up (`None`).
const MAX_DERIVATIVES: usize = 2000;

/// The longest derivative text before giving up (`None`).
const MAX_TEXT: usize = 20_000;

/// The total degree of `expr` in the variables `states` (names as exmex sees them), or `None`
/// when it is not a polynomial of degree at most [`MAX_DEGREE`] (or deciding would take too
/// long).
pub(super) fn polynomial_degree(expr: &Expr, states: &[&str]) -> Option<u32> {
    let mut budget = MAX_DERIVATIVES;
    let mut diff = |g: &Expr, var: &str| -> Option<Option<Expr>> {
        budget = budget.checked_sub(1)?;
        let d = derivative(g, var).ok()?;
        match d {
            Some(d) if d.unparse().len() > MAX_TEXT => None,
            d => Some(d),
        }
    };
    let top = MAX_DEGREE as usize + 1;
    for var in states {
        let mut g = expr.clone();
        for k in 1..=top {
            match diff(&g, var)? {
                None => break,
                Some(_) if k == top => return None,
                Some(d) => g = d,
            }
        }
    }
    // Level k holds the non-zero derivatives of order k, each with the index of the last
    // state it was differentiated by; continuing only with that state or later ones visits
    // each multiset once.
    let mut level: Vec<(Expr, usize)> = vec![(expr.clone(), 0)];
    for k in 1..=top {
        let mut next = Vec::new();
        for (g, first) in &level {
            for (j, var) in states.iter().enumerate().skip(*first) {
                if let Some(d) = diff(g, var)? {
                    next.push((d, j));
                }
            }
        }
        if next.is_empty() {
            return Some(k as u32 - 1);
        }
        level = next;
    }
    None
}
