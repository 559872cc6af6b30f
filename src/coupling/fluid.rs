//! The Eulerian fluid as the coupling's [`Medium`]: master points from the fixed grid and its
//! trilinear shape functions, nodal velocities and masses, impulses between the two phases of a
//! fluid step, and the frequency of its own explicit dynamics.

use super::Medium;
use crate::fluid::{shape_functions, Fluid};
use nalgebra::Vector3;

impl Medium for Fluid {
    fn master(&self, x: &Vector3<f64>) -> Option<([usize; 8], [f64; 8])> {
        let (e, xi) = self.locate([x.x, x.y, x.z])?;
        Some((self.element_nodes(e), shape_functions(xi)))
    }

    fn velocity(&self, node: usize) -> Vector3<f64> {
        Vector3::from(self.node_velocity(node))
    }

    fn mass(&self, node: usize) -> f64 {
        self.node_mass(node)
    }

    /// The impulse without the components the fluid's own conditions hold at the node (C125):
    /// they are the wall's or the inflow's reaction, so a later solve (another coupling's, or a
    /// wall's `settle` after the remap, where no condition is applied again) reads them unmoved.
    fn add_impulse(&mut self, node: usize, j: Vector3<f64>) {
        let held = self.held_components(node);
        let j = [0, 1, 2].map(|c| if held[c] { 0.0 } else { j[c] });
        self.add_nodal_impulse(node, j);
    }

    fn held(&self, node: usize) -> [bool; 3] {
        self.held_components(node)
    }

    /// ω = 2 (c + max|v|) / h of the master element, h its shortest edge along an axis that
    /// carries waves: the acoustic-plus-flow CFL of that element as a frequency (the artificial
    /// viscosity, which only lowers the fluid's own limit, is left out).
    fn frequency_at(&self, x: &Vector3<f64>) -> f64 {
        let Some((e, _)) = self.locate([x.x, x.y, x.z]) else { return 0.0 };
        let g = self.grid();
        let c = self.gas().sound_speed(self.density()[e], self.pressure()[e]);
        let nodes = self.element_nodes(e);
        (0..3)
            .filter(|&d| !g.is_trivial_axis(d, &self.bc))
            .map(|d| {
                let v = nodes.iter().map(|&n| self.velocity(d)[n].abs()).fold(0.0, f64::max);
                2.0 * (c + v) / g.h[d]
            })
            .fold(0.0, f64::max)
    }
}
