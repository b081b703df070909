//! A clamped-free Euler-Bernoulli beam (a cantilever) by Hermite cubic finite elements, in
//! units where the length, the bending stiffness `EI` and the mass per length `rho A` are 1,
//! with a cubic spring `k3 w^3` and a harmonic force `F cos(Omega t)` at the tip.
//!
//! Shared by the generator `examples/beam_matrices.rs`, the tests (`tests/beam.rs`) and the
//! benchmarks (`benches/mechanical.rs`) through `#[path]`, so all three use one model.
//!
//! Each element of length `l` has the dofs `(w_a, r_a, w_b, r_b)` (deflection and rotation of
//! its two nodes) and the textbook matrices
//! `K_e = EI / l^3 [[12, 6l, -12, 6l], [6l, 4l^2, -6l, 2l^2], [-12, -6l, 12, -6l], [6l, 2l^2, -6l, 4l^2]]`,
//! `M_e = rho A l / 420 [[156, 22l, 54, -13l], [22l, 4l^2, 13l, -3l^2], [54, 13l, 156, -22l], [-13l, -3l^2, -22l, 4l^2]]`.
//! The clamp removes node 0; the dofs are `w1, r1, ..., wN, rN` (`2 N` of them) and the tip
//! deflection is `wN`. The first natural frequency of the continuum is
//! `omega_1 = (beta_1 L)^2 sqrt(EI / (rho A L^4))` with `beta_1 L = 1.875104068711961`.

#![allow(dead_code)] // each user takes what it needs

use hb::systems::mechanical::{Element, Matrix, MechanicalError, Value};
use hb::systems::MechanicalSystem;

/// `beta_1 L` of the clamped-free beam: the first root of `cos(x) cosh(x) = -1`.
pub const BETA1_L: f64 = 1.875_104_068_711_961;

/// The damping ratio of the first mode (mass-proportional damping `D = 2 zeta omega_1 M`).
pub const ZETA: f64 = 0.01;

/// The assembled matrices of a cantilever of `elements` elements: lower and upper triangles,
/// 0-based `(row, col, value)`.
pub struct Cantilever {
    /// The number of elements.
    pub elements: usize,
    /// The mass matrix entries.
    pub mass: Vec<(usize, usize, f64)>,
    /// The stiffness matrix entries.
    pub stiffness: Vec<(usize, usize, f64)>,
}

impl Cantilever {
    /// Assembles the cantilever of `elements` equal elements.
    pub fn new(elements: usize) -> Self {
        let l = 1.0 / elements as f64;
        let k = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ];
        let m = [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ];
        let (ks, ms) = (1.0 / (l * l * l), l / 420.0);
        let mut mass = Vec::new();
        let mut stiffness = Vec::new();
        for e in 0..elements {
            // Global dof of local dof a: node e (a = 0, 1) and node e + 1 (a = 2, 3), node 0
            // clamped; node j >= 1 has dofs 2 (j - 1) and 2 (j - 1) + 1.
            let global = |a: usize| {
                let node = e + a / 2;
                (node > 0).then(|| 2 * (node - 1) + a % 2)
            };
            for a in 0..4 {
                for b in 0..4 {
                    if let (Some(i), Some(j)) = (global(a), global(b)) {
                        mass.push((i, j, ms * m[a][b]));
                        stiffness.push((i, j, ks * k[a][b]));
                    }
                }
            }
        }
        Self {
            elements,
            mass: sum_repeated(mass),
            stiffness: sum_repeated(stiffness),
        }
    }

    /// The number of dofs, `2 N`.
    pub fn dofs(&self) -> usize {
        2 * self.elements
    }

    /// The dof names `w1, r1, ..., wN, rN`.
    pub fn dof_names(&self) -> Vec<String> {
        (1..=self.elements)
            .flat_map(|j| [format!("w{j}"), format!("r{j}")])
            .collect()
    }

    /// A Newton tolerance above the residual's round-off floor, which grows with the largest
    /// stiffness entry `12 EI / l^3 = 12 N^3`: about `1e-14` of it, at least the default
    /// `1e-10` (`1.2e-4` at 1,000 elements).
    pub fn tolerance(&self) -> f64 {
        (1e-14 * 12.0 * (self.elements as f64).powi(3)).max(1e-10)
    }

    /// The tip deflection's name, `wN`.
    pub fn tip(&self) -> String {
        format!("w{}", self.elements)
    }

    /// The tip deflection's dof index, `2 N - 2`.
    pub fn tip_index(&self) -> usize {
        2 * self.elements - 2
    }

    /// The structure with the tip spring `k3 w^3` and the tip force `F cos(Omega t)`
    /// (parameters `F` and `Omega`, forced by `Omega`) and damping `2 zeta omega_1 M`.
    pub fn structure(
        &self,
        k3: f64,
        force: f64,
        omega: f64,
    ) -> Result<MechanicalSystem, MechanicalError> {
        let n = self.dofs();
        let matrix = |entries: &[(usize, usize, f64)]| {
            Matrix::sparse(
                n,
                n,
                entries
                    .iter()
                    .map(|&(i, j, v)| (i, j, Value::Number(v)))
                    .collect(),
            )
        };
        let omega_1 = BETA1_L * BETA1_L;
        MechanicalSystem::builder(format!("cantilever_{}", self.elements))
            .dofs(self.dof_names())
            .parameter("F", force)
            .parameter("Omega", omega)
            .mass(matrix(&self.mass))
            .stiffness(matrix(&self.stiffness))
            .rayleigh(2.0 * ZETA * omega_1, 0.0)
            .element(Element::cubic_spring([self.tip()], k3))
            .forcing(self.tip(), "F*cos(Omega*t)")
            .forced_by("Omega")
            .build()
    }
}

/// Sums entries at the same position; sorted by (row, col).
fn sum_repeated(mut entries: Vec<(usize, usize, f64)>) -> Vec<(usize, usize, f64)> {
    entries.sort_by_key(|&(i, j, _)| (i, j));
    let mut out: Vec<(usize, usize, f64)> = Vec::with_capacity(entries.len());
    for (i, j, v) in entries {
        match out.last_mut() {
            Some(last) if (last.0, last.1) == (i, j) => last.2 += v,
            _ => out.push((i, j, v)),
        }
    }
    out
}

/// A symmetric matrix in Matrix Market coordinate format (lower triangle, 1-based), with a
/// comment line.
pub fn matrix_market(n: usize, entries: &[(usize, usize, f64)], comment: &str) -> String {
    let lower: Vec<_> = entries.iter().filter(|&&(i, j, _)| i >= j).collect();
    let mut s = format!(
        "%%MatrixMarket matrix coordinate real symmetric\n% {comment}\n{n} {n} {}\n",
        lower.len()
    );
    for &&(i, j, v) in &lower {
        s.push_str(&format!("{} {} {v:e}\n", i + 1, j + 1));
    }
    s
}
