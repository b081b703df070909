//! Writes a cantilever's `M` and `K` as Matrix Market files and a spec that reads them: the
//! clamped beam of `examples/beam.toml` (20 elements, shipped) or a larger one.
//!
//! ```text
//! cargo run --example beam_matrices -- 20 examples        # the shipped example
//! cargo run --example beam_matrices -- 1000 /tmp/beam     # 2,000 dofs
//! hb solve /tmp/beam/beam.toml
//! ```
//!
//! The model is in `examples/beam/cantilever.rs`: Euler-Bernoulli, Hermite cubic elements,
//! length, `EI` and `rho A` all 1, clamped at one end, a cubic spring and a harmonic force at
//! the free end, damping of 1% in the first mode.

#[path = "beam/cantilever.rs"]
mod cantilever;

use std::path::PathBuf;
use std::process::ExitCode;

use cantilever::{matrix_market, Cantilever, BETA1_L, ZETA};

/// The spec, with `{dofs}` and the rest filled in.
fn spec(beam: &Cantilever) -> String {
    let names: Vec<String> = beam
        .dof_names()
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect();
    let omega_1 = BETA1_L * BETA1_L;
    let tip = beam.tip();
    format!(
        "# A clamped beam (cantilever) of {n} Hermite cubic Euler-Bernoulli elements, {dofs} dofs,\n\
         # with a cubic spring 20 w^3 and a force F cos(Omega t) at the tip; length, EI and\n\
         # rho A are 1, so the first natural frequency is omega_1 = 1.8751^2 = 3.516.\n\
         # M and K come from `cargo run --example beam_matrices -- {n} DIR`, which wrote this\n\
         # file; D is mass-proportional, 1% damping in the first mode.\n\
         #\n\
         #   hb solve examples/beam.toml\n\
         #\n\
         # `hb continue` on this file traces the resonance of [continuation], with Hill's\n\
         # stability (an eigenproblem of 880 unknowns) at every point.\n\
         [system]\n\
         dofs = [{names}]\n\
         \n\
         [parameters]\n\
         F = 0.01\n\
         Omega = 3.3\n\
         \n\
         [frequency]\n\
         parameter = \"Omega\"\n\
         \n\
         [matrices]\n\
         M = {{ file = \"beam-M.mtx\" }}\n\
         K = {{ file = \"beam-K.mtx\" }}\n\
         D = {{ rayleigh = [{alpha}, 0.0] }}\n\
         \n\
         [[nonlinear]]\n\
         kind = \"cubic_spring\"\n\
         dofs = [\"{tip}\"]\n\
         k3 = 20.0\n\
         \n\
         [forcing]\n\
         {tip} = \"F*cos(Omega*t)\"\n\
         \n\
         [harmonics]\n\
         max = 5\n\
         \n\
         [continuation]\n\
         parameter = \"Omega\"\n\
         from = 3.3\n\
         to = 3.9\n",
        n = beam.elements,
        dofs = beam.dofs(),
        names = names.join(", "),
        alpha = 2.0 * ZETA * omega_1,
    ) + &tolerance(beam)
}

/// `[solve] tolerance` above the residual's round-off floor ([`Cantilever::tolerance`]) for
/// more than 20 elements, and without stability (Hill's dense eigenproblem on the first-order
/// view would not fit) beyond 100; nothing (the default `1e-10`, stability on) up to 20.
fn tolerance(beam: &Cantilever) -> String {
    if beam.elements <= 20 {
        return String::new();
    }
    let stability = if beam.elements > 100 {
        "# Hill's method on this size is a dense eigenproblem too large to hold\nstability = false\n"
    } else {
        ""
    };
    format!(
        "\n[solve]\n# above the residual's round-off floor (stiffness entries up to 12 N^3)\n\
         tolerance = {:.1e}\n{stability}",
        beam.tolerance()
    )
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(elements), Some(dir)) = (
        args.first()
            .and_then(|a| a.parse::<usize>().ok())
            .filter(|&e| e > 0),
        args.get(1).map(PathBuf::from),
    ) else {
        eprintln!("usage: beam_matrices ELEMENTS DIR (ELEMENTS a positive integer)");
        return ExitCode::from(2);
    };
    let beam = Cantilever::new(elements);
    let n = beam.dofs();
    let files = [
        (
            "beam-M.mtx",
            matrix_market(n, &beam.mass, "cantilever mass matrix (consistent)"),
        ),
        (
            "beam-K.mtx",
            matrix_market(n, &beam.stiffness, "cantilever stiffness matrix"),
        ),
        ("beam.toml", spec(&beam)),
    ];
    for (name, text) in files {
        let path = dir.join(name);
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("cannot write {}: {e}", path.display());
            return ExitCode::from(1);
        }
        println!("wrote {}", path.display());
    }
    ExitCode::SUCCESS
}
