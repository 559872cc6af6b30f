//! Nodal normals and areas of a shell: what the coupling needs at each structure node.

use crate::shell::blt::Frame;
use crate::shell::Shell;
use nalgebra::Vector3;

/// The unit normal n_s of every node, the average of its elements' normals ê3 (weighted by their
/// areas), and the node's area A_s, a quarter of each adjacent element's area. A node with no
/// element gets a zero normal and area.
pub fn normals_and_areas(shell: &Shell) -> (Vec<Vector3<f64>>, Vec<f64>) {
    let n = shell.x.len();
    let mut normals = vec![Vector3::zeros(); n];
    let mut areas = vec![0.0; n];
    for q in &shell.mesh.quads {
        let f = Frame::new(&q.map(|i| shell.x[i]));
        let e3 = f.r.row(2).transpose();
        for &i in q {
            normals[i] += e3 * f.area;
            areas[i] += 0.25 * f.area;
        }
    }
    for v in normals.iter_mut() {
        let m = v.norm();
        if m > 0.0 {
            *v /= m;
        }
    }
    (normals, areas)
}
