//! The Eulerian fluid as the coupling's [`Medium`]: master points from the fixed grid and its
//! trilinear shape functions, nodal velocities and masses, nodal forces for the next step.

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

    fn add_force(&mut self, node: usize, f: Vector3<f64>) {
        self.add_nodal_force(node, [f.x, f.y, f.z]);
    }
}
