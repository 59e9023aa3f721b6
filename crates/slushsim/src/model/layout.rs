//! Where each quantity sits in the integrated state (docs/model.md §1, §18).
//!
//! Four layouts, each ordered so that every body couples only to bodies a
//! few places away and the Jacobian stays banded (the implicit solver then
//! factorises in O(N)):
//!
//! | model | state | dimension | band (kl, ku) |
//! |---|---|---|---|
//! | 1D | `[v_1..v_N, v_b, d]` | N + 2 | (1, 1) |
//! | 1D, thermal states | `[T_1, φ_1, v_1, …, T_N, φ_N, v_N, v_b, d]` | 3N + 2 | (3, 3) |
//! | planar | `[v_1x, v_1y, …, v_Nx, v_Ny, v_bx, v_by, d_x, d_y]` | 2N + 4 | (3, 3) |
//! | planar, thermal states | `[T_1, φ_1, v_1x, v_1y, …, v_bx, v_by, d_x, d_y]` | 4N + 4 | (5, 5) |
//!
//! The bands: in the planar layout `v_ix` sees `v_{i+1,y}` three places on
//! (the isotropic viscosity couples the components through |γ̇|), and the
//! sub-block's x row sees `d_y` three places on when a rotated frame makes
//! the stiffness matrix full; with thermal states `v_ix` sees `v_{i+1,y}`
//! and `v_{i−1,x}` five places away, `T_N` sees `v_by` five places on.

/// The state layout of a model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    /// Number of layers N.
    pub layers: usize,
    /// Whether φ_i and T_i are states (viscosity coupling, or a column that
    /// can gain mass; docs/model.md §16).
    pub thermal: bool,
    /// Whether velocities and the deflection are vectors in the contact
    /// plane (docs/model.md §18).
    pub planar: bool,
    /// Places per layer: 1, 3 (T, φ, v), 2 (v_x, v_y) or 4 (T, φ, v_x, v_y)
    /// (kept, not matched per index: the index functions sit in the inner loops).
    stride: usize,
    /// Place of v_i in its layer's block: 0, or 2 after T_i and φ_i.
    v_offset: usize,
}

impl StateLayout {
    /// The layout of a model of `layers` layers, with or without thermal
    /// states, 1D or planar.
    pub fn new(layers: usize, thermal: bool, planar: bool) -> Self {
        let stride = match (thermal, planar) {
            (false, false) => 1,
            (true, false) => 3,
            (false, true) => 2,
            (true, true) => 4,
        };
        StateLayout {
            layers,
            thermal,
            planar,
            stride,
            v_offset: if thermal { 2 } else { 0 },
        }
    }

    /// This layout made planar (or not).
    pub(crate) fn with_planar(self, planar: bool) -> Self {
        StateLayout::new(self.layers, self.thermal, planar)
    }

    #[inline]
    fn stride(&self) -> usize {
        self.stride
    }

    /// Index of v_i (0-based layer i; its x component in the planar model).
    #[inline]
    pub fn iv(&self, i: usize) -> usize {
        self.stride * i + self.v_offset
    }
    /// Index of v_iy (planar only).
    #[inline]
    pub(crate) fn ivy(&self, i: usize) -> usize {
        self.iv(i) + 1
    }
    /// Index of the temperature T_i (thermal states only).
    #[inline]
    pub(crate) fn itemp(&self, i: usize) -> usize {
        self.stride() * i
    }
    /// Index of the ice fraction φ_i (thermal states only).
    #[inline]
    pub fn iphi(&self, i: usize) -> usize {
        self.stride() * i + 1
    }
    /// Index of v_b (its x component in the planar model).
    #[inline]
    pub fn ivb(&self) -> usize {
        self.stride() * self.layers
    }
    /// Index of v_by (planar only).
    #[inline]
    pub(crate) fn ivby(&self) -> usize {
        self.ivb() + 1
    }
    /// Index of the deflection d (d_x in the planar model).
    #[inline]
    pub fn id(&self) -> usize {
        if self.planar {
            self.ivb() + 2
        } else {
            self.ivb() + 1
        }
    }
    /// Index of d_y (planar only).
    #[inline]
    pub(crate) fn idy(&self) -> usize {
        self.id() + 1
    }
    /// State dimension.
    #[inline]
    pub fn dim(&self) -> usize {
        if self.planar {
            self.ivb() + 4
        } else {
            self.ivb() + 2
        }
    }
    /// Sub- and super-diagonals of the Jacobian (see the module docs).
    pub fn bandwidth(&self) -> (usize, usize) {
        match (self.thermal, self.planar) {
            (false, false) => (1, 1),
            (true, false) | (false, true) => (3, 3),
            (true, true) => (5, 5),
        }
    }
    /// Whether index `k` is the x component of a planar vector (a layer
    /// velocity, v_b or d), whose y component is `k + 1`.
    #[inline]
    pub(crate) fn is_vector_start(&self, k: usize) -> bool {
        if !self.planar {
            return false;
        }
        let b = self.ivb();
        if k >= b {
            return k == b || k == b + 2;
        }
        k % self.stride() == self.stride() - 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every layout numbers 0..dim once, and the vectors start where the
    /// index functions say.
    #[test]
    fn each_layout_covers_its_dimension_exactly_once() {
        for layers in [1, 2, 9] {
            for (thermal, planar) in [(false, false), (true, false), (false, true), (true, true)] {
                let l = StateLayout::new(layers, thermal, planar);
                let mut seen = Vec::new();
                for i in 0..layers {
                    seen.push(l.iv(i));
                    if planar {
                        seen.push(l.ivy(i));
                    }
                    if thermal {
                        seen.extend([l.itemp(i), l.iphi(i)]);
                    }
                }
                seen.extend([l.ivb(), l.id()]);
                if planar {
                    seen.extend([l.ivby(), l.idy()]);
                }
                seen.sort_unstable();
                assert_eq!(seen, (0..l.dim()).collect::<Vec<_>>(), "{l:?}");
                let starts: Vec<usize> = (0..l.dim()).filter(|&k| l.is_vector_start(k)).collect();
                let mut want: Vec<usize> = Vec::new();
                if planar {
                    want.extend((0..layers).map(|i| l.iv(i)));
                    want.extend([l.ivb(), l.id()]);
                }
                assert_eq!(starts, want, "{l:?}");
            }
        }
        // the 1D layouts are those the model always had
        let l = StateLayout::new(9, false, false);
        assert_eq!((l.iv(3), l.ivb(), l.id(), l.dim()), (3, 9, 10, 11));
        let l = StateLayout::new(9, true, false);
        assert_eq!(
            (l.itemp(1), l.iphi(1), l.iv(1), l.ivb(), l.id()),
            (3, 4, 5, 27, 28)
        );
    }
}
