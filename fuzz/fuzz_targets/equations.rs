//! Fuzzes the equation parser: any string as the right-hand side of a user-defined system
//! must either build a system (whose evaluation then never panics) or give an error value.
#![no_main]

use hb_core::{Dynamics, FrequencyKind};
use hb_systems::equations::EquationSystem;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // First line: the equation of v; an optional second line: the equation of x.
    let mut lines = text.splitn(2, '\n');
    let v_eq = lines.next().unwrap_or("");
    let x_eq = lines.next().unwrap_or("v");
    let states = vec!["x".to_string(), "v".to_string()];
    let params = vec![("a".to_string(), 0.7), ("Omega".to_string(), 1.0)];
    let Ok(sys) = EquationSystem::new(
        "fuzz",
        states,
        [("x", x_eq), ("v", v_eq)],
        params,
        FrequencyKind::Parameter(1),
    ) else {
        return;
    };
    let p = [0.7, 1.0];
    let mut out = [0.0; 2];
    let mut jac = vec![0.0; sys.jacobian_pattern().len()];
    for &(x, v, t) in &[
        (0.0, 0.0, 0.0),
        (1.5, -2.0, 0.3),
        (-1e3, 1e-3, 7.0),
        (f64::MAX, 1.0, 1.0),
    ] {
        sys.rhs(t, &[x, v], &p, &mut out);
        sys.jacobian(t, &[x, v], &p, &mut jac);
    }
    let _ = sys.info().hints().polynomial_degree;
});
