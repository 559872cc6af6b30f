//! Boundary conditions (Eq 6–7), slip walls, periodic faces and ambient elements.
//!
//! Contract (face f = 2d for the low face of axis d, 2d + 1 for the high face; outward normal
//! n = −e_d or +e_d):
//! - Wall: the normal velocity component of every node of the face is zero after each velocity
//!   update and after the remap; the volume (hence mass, energy, momentum) flux through it is then
//!   zero.
//! - Periodic: no nodes of its own (node plane n_d is node plane 0, see `grid`); fluxes wrap.
//! - Inflow (Eq 6; g constant or ramped linearly from 0 over `ramp_time`): every node of the
//!   face has velocity g(t^{n+1}) after the velocity update and the remap (applied before walls, so
//!   a wall on an adjacent face still zeroes its own normal component at the shared edge). The
//!   gas entering has the inflow's ρ and p, or the boundary element's own where not given.
//! - Outflow (Eq 7 with h = −p_out n): each face element adds the nodal force −p_out (A/4) n to
//!   each of its 4 face nodes; the gas outside has the boundary element's state (zero gradient).
//! - Ambient elements: ρ and e reset to the region's state after every step (a reservoir: mass
//!   and energy are not conserved there); their nodes move freely.

use super::config::BoundarySpec;
use super::{Fluid, IdealGas};

impl Fluid {
    /// Calls `f(node)` for every node of face `face` (none for a periodic face).
    pub(crate) fn for_each_face_node(&self, face: usize, mut f: impl FnMut(usize)) {
        let g = &self.grid;
        let d = face / 2;
        if g.periodic[d] {
            return;
        }
        let a = if face % 2 == 0 { 0 } else { g.n[d] };
        let (d1, d2) = ((d + 1) % 3, (d + 2) % 3);
        for t2 in 0..g.nn[d2] {
            for t1 in 0..g.nn[d1] {
                let mut ijk = [0; 3];
                ijk[d] = a;
                ijk[d1] = t1;
                ijk[d2] = t2;
                f(g.node(ijk[0], ijk[1], ijk[2]));
            }
        }
    }

    /// Imposes the velocity conditions: inflow velocities v = g(t) (Eq 6, `g` ramped linearly from 0
    /// over `ramp_time`), then zero normal velocity on walls.
    /// With `track_ke`, the kinetic energy removed by the walls is added to `dke`.
    pub(crate) fn apply_velocity_bcs(&mut self, track_ke: bool) {
        self.stable = None;
        for face in 0..6 {
            if let BoundarySpec::Inflow(inf) = &self.bc[face] {
                let g = inf.velocity_at(self.t_bc);
                for &n in &self.face_nodes[face] {
                    for c in 0..3 {
                        self.v[c][n] = g[c];
                    }
                }
            }
        }
        for face in 0..6 {
            if matches!(self.bc[face], BoundarySpec::Wall) {
                let d = face / 2;
                for &n in &self.face_nodes[face] {
                    let vn = self.v[d][n];
                    if track_ke {
                        self.dke[n] += 0.5 * self.mass[n] * vn * vn;
                    }
                    self.v[d][n] = 0.0;
                }
            }
        }
    }

    /// The nodes of every face (empty for periodic faces).
    pub(crate) fn build_face_nodes(&mut self) {
        for face in 0..6 {
            let mut nodes = Vec::new();
            self.for_each_face_node(face, |n| nodes.push(n));
            self.face_nodes[face] = nodes;
        }
    }

    /// Precomputes the outflow traction of Eq 7, σ·n = h = −p_out n, as nodal forces −p_out (A/4) n
    /// \[N\] on the four nodes of each face element.
    pub(crate) fn build_outflow_forces(&mut self) {
        self.outflow_force.clear();
        let g = self.grid.clone();
        for face in 0..6 {
            let BoundarySpec::Outflow(out) = &self.bc[face] else { continue };
            let d = face / 2;
            let sign = if face % 2 == 0 { -1.0 } else { 1.0 };
            let mut f = [0.0; 3];
            f[d] = -out.pressure * 0.25 * g.face_area(d) * sign;
            let a = if face % 2 == 0 { 0 } else { g.n[d] - 1 };
            for el in 0..g.num_elements() {
                if g.elem_ijk(el)[d] != a {
                    continue;
                }
                let nodes = g.element_nodes(el);
                for (loc, &n) in nodes.iter().enumerate() {
                    if super::grid::SIGN[d][loc] == sign {
                        self.outflow_force.push((n, f));
                    }
                }
            }
        }
    }

    /// Resets the ambient elements to their state.
    pub(crate) fn apply_ambient(&mut self) {
        self.stable = None;
        for &(el, r, e) in &self.ambient {
            self.rho[el] = r;
            self.e[el] = e;
        }
    }
}

/// State (ρ, e) of the gas beyond a non-periodic face with condition `bc`, whose boundary element
/// has state (`rho`, `e`): the inflow's where given, else the element's own (zero gradient).
#[inline]
pub(crate) fn ghost_state(bc: &BoundarySpec, gas: IdealGas, rho: f64, e: f64) -> (f64, f64) {
    match bc {
        BoundarySpec::Inflow(inf) => {
            let r = inf.rho.unwrap_or(rho);
            let en = match inf.p {
                Some(p) => gas.energy(r, p),
                None => e,
            };
            (r, en)
        }
        _ => (rho, e),
    }
}
