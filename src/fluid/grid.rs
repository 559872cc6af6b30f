//! The fixed Cartesian grid of 8-node hexahedra.
//!
//! Contract:
//! - Elements `(i, j, k)`, `0 <= i < nx` etc., are numbered `e = i + nx (j + ny k)` (x fastest).
//! - Nodes `(I, J, K)` are numbered `n = I + nnx (J + nny K)`. Along a non-periodic axis there are
//!   `n + 1` node planes; along a periodic axis only `n` (node plane `n` *is* node plane 0), so the
//!   assembly of forces and masses wraps by itself and no ghost nodes are needed.
//! - Local node order of a hexahedron (also VTK_HEXAHEDRON's): 0 = (0,0,0), 1 = (1,0,0),
//!   2 = (1,1,0), 3 = (0,1,0), 4 = (0,0,1), 5 = (1,0,1), 6 = (1,1,1), 7 = (0,1,1), offsets in
//!   (x, y, z). `SIGN[d][a]` is the sign ±1 of local node `a` along axis `d`.
//! - Faces normal to axis `d` are numbered per element line: face `a` (`0 <= a <= n_d`) of line
//!   `(j, k)` separates elements `a − 1` and `a`; every line stores `n_d + 1` faces even when the
//!   axis is periodic (face `n_d` then repeats face 0).
//! - Isoparametric coordinates ξ ∈ [−1, 1]³, with ξ = −1 on the element's low face.

/// Sign of each local node along each axis.
pub const SIGN: [[f64; 8]; 3] = [
    [-1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0],
    [-1.0, -1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0],
];

/// Offsets (0 or 1) of each local node along each axis.
pub const OFFSET: [[usize; 3]; 8] =
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]];

/// Trilinear shape functions N_a(ξ) = (1 + s_x ξ)(1 + s_y η)(1 + s_z ζ)/8 of the 8 nodes.
pub fn shape_functions(xi: [f64; 3]) -> [f64; 8] {
    let mut n = [0.0; 8];
    for (a, na) in n.iter_mut().enumerate() {
        *na = 0.125 * (1.0 + SIGN[0][a] * xi[0]) * (1.0 + SIGN[1][a] * xi[1]) * (1.0 + SIGN[2][a] * xi[2]);
    }
    n
}

/// The grid: geometry, counts and index arithmetic.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Lowest corner \[m\].
    pub origin: [f64; 3],
    /// Element edge lengths per axis \[m\].
    pub h: [f64; 3],
    /// Elements per axis.
    pub n: [usize; 3],
    /// Periodic axes.
    pub periodic: [bool; 3],
    /// Distinct node planes per axis (`n` if periodic, else `n + 1`).
    pub nn: [usize; 3],
    /// `plane[d][a]`: contribution of node plane `a` (`0 <= a <= n_d`, wrapped) to a node index,
    /// so that node `(I, J, K)` is `plane[0][I] + plane[1][J] + plane[2][K]`.
    pub plane: [Vec<usize>; 3],
}

impl Grid {
    /// A grid of `n` elements per axis on `[origin, origin + lengths]`.
    pub fn new(origin: [f64; 3], lengths: [f64; 3], n: [usize; 3], periodic: [bool; 3]) -> Self {
        let h = [lengths[0] / n[0] as f64, lengths[1] / n[1] as f64, lengths[2] / n[2] as f64];
        let nn = [0, 1, 2].map(|d| if periodic[d] { n[d] } else { n[d] + 1 });
        let stride = [1, nn[0], nn[0] * nn[1]];
        let plane = [0, 1, 2].map(|d| (0..=n[d]).map(|a| (a % nn[d]) * stride[d]).collect());
        Self { origin, h, n, periodic, nn, plane }
    }

    /// Number of elements.
    pub fn num_elements(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Number of distinct nodes.
    pub fn num_nodes(&self) -> usize {
        self.nn[0] * self.nn[1] * self.nn[2]
    }

    /// Volume of every element \[m³\].
    pub fn volume(&self) -> f64 {
        self.h[0] * self.h[1] * self.h[2]
    }

    /// Area of a face normal to axis `d` \[m²\].
    pub fn face_area(&self, d: usize) -> f64 {
        self.volume() / self.h[d]
    }

    /// Element index of `(i, j, k)`.
    #[inline]
    pub fn elem(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.n[0] * (j + self.n[1] * k)
    }

    /// `(i, j, k)` of element `e`.
    pub fn elem_ijk(&self, e: usize) -> [usize; 3] {
        [e % self.n[0], (e / self.n[0]) % self.n[1], e / (self.n[0] * self.n[1])]
    }

    /// Node index of node plane indices `(I, J, K)`, wrapping periodic axes (`I = n` is `I = 0`).
    #[inline]
    pub fn node(&self, i: usize, j: usize, k: usize) -> usize {
        let w = |a: usize, d: usize| if a >= self.nn[d] { a - self.nn[d] } else { a };
        w(i, 0) + self.nn[0] * (w(j, 1) + self.nn[1] * w(k, 2))
    }

    /// `(I, J, K)` of node `n`.
    pub fn node_ijk(&self, n: usize) -> [usize; 3] {
        [n % self.nn[0], (n / self.nn[0]) % self.nn[1], n / (self.nn[0] * self.nn[1])]
    }

    /// The 8 nodes of element `e` in local order (see the module header).
    pub fn element_nodes(&self, e: usize) -> [usize; 8] {
        let [i, j, k] = self.elem_ijk(e);
        // OFFSET written out: its `map` was left as calls (callgrind, the coupling's master points).
        let [px, py, pz] = &self.plane;
        let (x0, x1, y0, y1, z0, z1) = (px[i], px[i + 1], py[j], py[j + 1], pz[k], pz[k + 1]);
        [x0 + y0 + z0, x1 + y0 + z0, x1 + y1 + z0, x0 + y1 + z0, x0 + y0 + z1, x1 + y0 + z1, x1 + y1 + z1, x0 + y1 + z1]
    }

    /// Centre of element `e` \[m\].
    pub fn element_centre(&self, e: usize) -> [f64; 3] {
        let ijk = self.elem_ijk(e);
        [0, 1, 2].map(|d| self.origin[d] + (ijk[d] as f64 + 0.5) * self.h[d])
    }

    /// Position of node `n` \[m\] (on a periodic axis, the low copy of the node).
    pub fn node_position(&self, n: usize) -> [f64; 3] {
        let ijk = self.node_ijk(n);
        [0, 1, 2].map(|d| self.origin[d] + ijk[d] as f64 * self.h[d])
    }

    /// The element containing point `x` and the point's isoparametric coordinates in it.
    /// Periodic axes wrap `x` into the box; `None` outside a non-periodic axis. Points on an
    /// interior face belong to the element above it.
    pub fn locate(&self, x: [f64; 3]) -> Option<(usize, [f64; 3])> {
        let mut ijk = [0usize; 3];
        let mut xi = [0.0; 3];
        for d in 0..3 {
            let len = self.h[d] * self.n[d] as f64;
            let mut s = (x[d] - self.origin[d]) / self.h[d];
            if self.periodic[d] {
                s = (x[d] - self.origin[d]).rem_euclid(len) / self.h[d];
            } else if !(s >= 0.0 && s <= self.n[d] as f64) {
                return None;
            }
            let i = (s.floor() as usize).min(self.n[d] - 1);
            ijk[d] = i;
            xi[d] = 2.0 * (s - i as f64) - 1.0;
        }
        Some((self.elem(ijk[0], ijk[1], ijk[2]), xi))
    }

    /// Index of face `(i, j, k)` normal to axis `d` (`ijk[d]` from 0 to `n_d`) in the face arrays
    /// of that axis (element numbering with `n_d + 1` along `d`).
    #[inline]
    pub fn face(&self, d: usize, i: usize, j: usize, k: usize) -> usize {
        let mut n = self.n;
        n[d] += 1;
        i + n[0] * (j + n[1] * k)
    }

    /// Stride of element (and face) indices along axis `d`.
    #[inline]
    pub fn elem_stride(&self, d: usize) -> usize {
        [1, self.n[0], self.n[0] * self.n[1]][d]
    }

    /// Stride of node indices along axis `d`.
    #[inline]
    pub fn node_stride(&self, d: usize) -> usize {
        [1, self.nn[0], self.nn[0] * self.nn[1]][d]
    }

    /// True when nothing can vary along axis `d`: one element and periodic or walls on both
    /// sides (the axis of a 1D or 2D problem).
    pub fn is_trivial_axis(&self, d: usize, bc: &[super::BoundarySpec; 6]) -> bool {
        use super::BoundarySpec::{Periodic, Wall};
        self.n[d] == 1 && matches!((&bc[2 * d], &bc[2 * d + 1]), (Periodic, Periodic) | (Wall, Wall))
    }

    /// Node-to-element adjacency along axis `d`: for node plane `a`, the element indices along
    /// `d` on its two sides (low, high) with weights 1 (exists) or 0 (outside the box).
    pub fn adjacent_along(&self, d: usize, a: usize) -> [(usize, f64); 2] {
        let n = self.n[d];
        if self.periodic[d] {
            [((a + n - 1) % n, 1.0), (a % n, 1.0)]
        } else {
            let lo = if a >= 1 { (a - 1, 1.0) } else { (0, 0.0) };
            let hi = if a < n { (a, 1.0) } else { (n - 1, 0.0) };
            [lo, hi]
        }
    }
}

/// The four x rows of nodes around the element row (j, k): node index bases without the x
/// part, in the order (j, k), (j + 1, k), (j, k + 1), (j + 1, k + 1). The element loops walk a
/// row in x and take each element's nodes from it ([`NodeRows::nodes`]); gathers slide along
/// the row, the low x face of element i being the high x face of element i − 1
/// ([`NodeRows::face`], [`NodeRows::hex`]): 4 loads per element and field instead of 8.
#[derive(Debug, Clone, Copy)]
pub struct NodeRows([usize; 4]);

impl Grid {
    /// The node rows around element row (j, k).
    #[inline]
    pub fn node_rows(&self, j: usize, k: usize) -> NodeRows {
        let [_, py, pz] = &self.plane;
        NodeRows([py[j] + pz[k], py[j + 1] + pz[k], py[j] + pz[k + 1], py[j + 1] + pz[k + 1]])
    }
}

impl NodeRows {
    /// The 8 nodes (local order) of the element between node planes `x_lo` and `x_hi`
    /// (`plane[0]` entries of its i and i + 1).
    #[inline(always)]
    pub fn nodes(&self, x_lo: usize, x_hi: usize) -> [usize; 8] {
        let r = &self.0;
        [x_lo + r[0], x_hi + r[0], x_hi + r[1], x_lo + r[1], x_lo + r[2], x_hi + r[2], x_hi + r[3], x_lo + r[3]]
    }

    /// Values of node field `f` on node plane `x` (a `plane[0]` entry) of the four rows.
    #[inline(always)]
    pub fn face(&self, x: usize, f: &[f64]) -> [f64; 4] {
        let r = &self.0;
        [f[x + r[0]], f[x + r[1]], f[x + r[2]], f[x + r[3]]]
    }

    /// The 8 local-order values of an element from those of its low and high x faces.
    #[inline(always)]
    pub fn hex(lo: [f64; 4], hi: [f64; 4]) -> [f64; 8] {
        [lo[0], hi[0], hi[1], lo[1], lo[2], hi[2], hi[3], lo[3]]
    }

    // The three-component forms are written out: `[0, 1, 2].map(..)` was left as calls in these
    // loops (callgrind: 90 M instructions in `array::Drain` on the 32³ bench box).
    /// [`NodeRows::face`] of each component of a vector field.
    #[inline(always)]
    pub fn face3(&self, x: usize, f: &[Vec<f64>; 3]) -> [[f64; 4]; 3] {
        [self.face(x, &f[0]), self.face(x, &f[1]), self.face(x, &f[2])]
    }

    /// [`NodeRows::hex`] of each component.
    #[inline(always)]
    pub fn hex3(lo: &[[f64; 4]; 3], hi: &[[f64; 4]; 3]) -> [[f64; 8]; 3] {
        [Self::hex(lo[0], hi[0]), Self::hex(lo[1], hi[1]), Self::hex(lo[2], hi[2])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_partition_unity_and_interpolate_nodes() {
        let n = shape_functions([0.3, -0.7, 0.1]);
        assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        for a in 0..8 {
            let xi = [SIGN[0][a], SIGN[1][a], SIGN[2][a]];
            let n = shape_functions(xi);
            for (b, nb) in n.iter().enumerate() {
                assert_eq!(*nb, if a == b { 1.0 } else { 0.0 });
            }
        }
    }

    #[test]
    fn locate_and_wrap() {
        let g = Grid::new([0.0; 3], [1.0, 2.0, 3.0], [4, 2, 3], [true, false, false]);
        let (e, xi) = g.locate([1.1, 0.5, 2.9]).unwrap();
        assert_eq!(g.elem_ijk(e), [0, 0, 2]);
        assert!((xi[0] - (2.0 * 0.4 - 1.0)).abs() < 1e-12);
        assert!(g.locate([0.5, -0.1, 0.0]).is_none());
        assert_eq!(g.nn, [4, 3, 4]);
        assert_eq!(g.node(4, 0, 0), g.node(0, 0, 0));
    }

    #[test]
    fn node_rows_give_element_nodes() {
        let g = Grid::new([0.0; 3], [1.0; 3], [3, 2, 2], [true, false, true]);
        let f: Vec<f64> = (0..g.num_nodes()).map(|n| n as f64).collect();
        for el in 0..g.num_elements() {
            let [i, j, k] = g.elem_ijk(el);
            let rows = g.node_rows(j, k);
            let (lo, hi) = (g.plane[0][i], g.plane[0][i + 1]);
            assert_eq!(rows.nodes(lo, hi), g.element_nodes(el));
            let vals = NodeRows::hex(rows.face(lo, &f), rows.face(hi, &f));
            assert_eq!(vals, g.element_nodes(el).map(|n| n as f64));
        }
    }
}
