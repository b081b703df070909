//! The packed unknown vector of the bordered Newton systems: `y = (X, [omega], p_free...)`.
//!
//! The HB coefficients `X` come first (layout of [`crate::spectral::basis`]), then the base
//! frequency `omega` when it is an unknown (autonomous systems), then the free parameters in
//! the order they were freed. [`PackedLayout`] is the one place that knows these offsets:
//! [`crate::problem::bordered`], [`crate::problem::extended`], [`crate::problem::autonomous`],
//! continuation and inverse problems read and write `y` (and tangents, which share the layout)
//! through it.

/// Where each part of a packed unknown vector lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PackedLayout {
    coefficients: usize,
    autonomous: bool,
    free: usize,
}

impl PackedLayout {
    /// The layout of `coefficients` HB coefficients, `omega` when `autonomous`, and `free`
    /// free parameters.
    pub fn new(coefficients: usize, autonomous: bool, free: usize) -> Self {
        Self {
            coefficients,
            autonomous,
            free,
        }
    }

    /// The length of the packed vector.
    pub fn len(&self) -> usize {
        self.coefficients + usize::from(self.autonomous) + self.free
    }

    /// Whether the packed vector is empty (no coefficients and no other unknown).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The number of HB coefficients `M`.
    pub fn coefficient_count(&self) -> usize {
        self.coefficients
    }

    /// Whether `omega` is an unknown.
    pub fn autonomous(&self) -> bool {
        self.autonomous
    }

    /// The number of free parameters.
    pub fn free_count(&self) -> usize {
        self.free
    }

    /// The index of `omega` in the packed vector, when it is an unknown.
    pub fn omega_index(&self) -> Option<usize> {
        self.autonomous.then_some(self.coefficients)
    }

    /// The index of the first free parameter.
    pub fn free_start(&self) -> usize {
        self.coefficients + usize::from(self.autonomous)
    }

    /// The index of free parameter `j`.
    pub fn parameter_index(&self, j: usize) -> usize {
        self.free_start() + j
    }

    /// The coefficients `X` of `y`.
    pub fn coefficients<'y>(&self, y: &'y [f64]) -> &'y [f64] {
        &y[..self.coefficients]
    }

    /// The coefficients `X` of `y`, to write.
    pub fn coefficients_mut<'y>(&self, y: &'y mut [f64]) -> &'y mut [f64] {
        &mut y[..self.coefficients]
    }

    /// `omega` in `y`, when it is an unknown.
    pub fn omega(&self, y: &[f64]) -> Option<f64> {
        self.omega_index().map(|i| y[i])
    }

    /// `omega` in `y` to write, when it is an unknown.
    pub fn omega_mut<'y>(&self, y: &'y mut [f64]) -> Option<&'y mut f64> {
        self.omega_index().map(move |i| &mut y[i])
    }

    /// The free parameters of `y`.
    pub fn parameters<'y>(&self, y: &'y [f64]) -> &'y [f64] {
        &y[self.free_start()..self.len()]
    }

    /// Free parameter `j` of `y`.
    pub fn parameter(&self, y: &[f64], j: usize) -> f64 {
        y[self.parameter_index(j)]
    }

    /// Free parameter `j` of `y`, to write.
    pub fn parameter_mut<'y>(&self, y: &'y mut [f64], j: usize) -> &'y mut f64 {
        &mut y[self.parameter_index(j)]
    }

    /// The packed vector of coefficients `x`, `omega` (dropped unless it is an unknown) and
    /// the free parameters `free`.
    pub fn pack(&self, x: &[f64], omega: f64, free: &[f64]) -> Vec<f64> {
        let mut y = Vec::with_capacity(self.len());
        y.extend_from_slice(x);
        if self.autonomous {
            y.push(omega);
        }
        y.extend_from_slice(free);
        y
    }

    /// The unit vector along free parameter `j`, `sign` in that entry and zeros elsewhere.
    pub fn parameter_direction(&self, j: usize, sign: f64) -> Vec<f64> {
        let mut e = vec![0.0; self.len()];
        *self.parameter_mut(&mut e, j) = sign;
        e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_are_where_the_layout_says() {
        let forced = PackedLayout::new(3, false, 1);
        let y = forced.pack(&[1.0, 2.0, 3.0], 9.0, &[4.0]);
        assert_eq!(y, vec![1.0, 2.0, 3.0, 4.0]);
        assert_eq!(forced.omega(&y), None);
        assert_eq!(forced.parameter(&y, 0), 4.0);
        assert_eq!(forced.coefficients(&y), &[1.0, 2.0, 3.0]);

        let auto = PackedLayout::new(2, true, 2);
        let mut y = auto.pack(&[1.0, 2.0], 0.5, &[3.0, 4.0]);
        assert_eq!(auto.len(), 5);
        assert_eq!(auto.omega(&y), Some(0.5));
        assert_eq!(auto.parameters(&y), &[3.0, 4.0]);
        *auto.parameter_mut(&mut y, 1) = 7.0;
        if let Some(w) = auto.omega_mut(&mut y) {
            *w = 0.25;
        }
        auto.coefficients_mut(&mut y)[0] = -1.0;
        assert_eq!(y, vec![-1.0, 2.0, 0.25, 3.0, 7.0]);
        assert_eq!(
            auto.parameter_direction(0, -1.0),
            vec![0.0, 0.0, 0.0, -1.0, 0.0]
        );
    }
}
