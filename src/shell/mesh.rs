//! Quadrilateral shell meshes: node positions and corner indices (counter-clockwise from +z for the
//! flat generators), with generators for the test and scene geometries.

use nalgebra::Vector3;

#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    pub nodes: Vec<Vector3<f64>>,
    pub quads: Vec<[usize; 4]>,
}

impl Mesh {
    /// A flat `lx × ly` rectangle in the z = 0 plane from the origin, `nx × ny` elements.
    /// Node (i, j) has index `j (nx + 1) + i`.
    pub fn rectangle(lx: f64, ly: f64, nx: usize, ny: usize) -> Mesh {
        let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push(Vector3::new(lx * i as f64 / nx as f64, ly * j as f64 / ny as f64, 0.0));
            }
        }
        let id = |i: usize, j: usize| j * (nx + 1) + i;
        let mut quads = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh { nodes, quads }
    }

    /// A flat disc of radius `a` in the z = 0 plane: a central square block of `n × n` elements
    /// and four mapped blocks of `n × m` elements out to the circle (an "O-grid"). `n` is even.
    pub fn disc(a: f64, n: usize, m: usize) -> Mesh {
        let s = 0.4 * a; // half-side of the central square
        let mut nodes: Vec<Vector3<f64>> = Vec::new();
        let mut index = std::collections::HashMap::new();
        let mut node = |p: Vector3<f64>, nodes: &mut Vec<Vector3<f64>>| -> usize {
            // Merge coincident nodes of neighbouring blocks by their position rounded to 1e-9 a.
            let key = ((p.x / a * 1e9).round() as i64, (p.y / a * 1e9).round() as i64);
            *index.entry(key).or_insert_with(|| {
                nodes.push(p);
                nodes.len() - 1
            })
        };
        let mut quads = Vec::new();
        // Central square.
        let sq = |i: usize, j: usize| {
            Vector3::new(-s + 2.0 * s * i as f64 / n as f64, -s + 2.0 * s * j as f64 / n as f64, 0.0)
        };
        for j in 0..n {
            for i in 0..n {
                let c = [sq(i, j), sq(i + 1, j), sq(i + 1, j + 1), sq(i, j + 1)];
                quads.push(c.map(|p| node(p, &mut nodes)));
            }
        }
        // Four blocks: each maps (t along the square side, r from square to circle).
        for side in 0..4 {
            let rot = |p: (f64, f64)| {
                let (c, sn) = [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][side];
                Vector3::new(c * p.0 - sn * p.1, sn * p.0 + c * p.1, 0.0)
            };
            let point = |i: usize, k: usize| {
                let t = -1.0 + 2.0 * i as f64 / n as f64;
                let inner = (s, s * t);
                let ang = t * std::f64::consts::FRAC_PI_4;
                let outer = (a * ang.cos(), a * ang.sin());
                let r = k as f64 / m as f64;
                rot((inner.0 + r * (outer.0 - inner.0), inner.1 + r * (outer.1 - inner.1)))
            };
            for k in 0..m {
                for i in 0..n {
                    // Inner-low, outer-low, outer-high, inner-high: counter-clockwise seen from +z.
                    let c = [point(i, k), point(i, k + 1), point(i + 1, k + 1), point(i + 1, k)];
                    quads.push(c.map(|p| node(p, &mut nodes)));
                }
            }
        }
        Mesh { nodes, quads }
    }

    /// The irregular five-element patch of MacNeal and Harder (1985) on the unit-free square
    /// `0.24 × 0.12`: four outer nodes and four interior ones.
    pub fn patch() -> Mesh {
        let p = |x: f64, y: f64| Vector3::new(x, y, 0.0);
        let nodes = vec![
            p(0.0, 0.0),
            p(0.24, 0.0),
            p(0.24, 0.12),
            p(0.0, 0.12),
            p(0.04, 0.02),
            p(0.18, 0.03),
            p(0.16, 0.08),
            p(0.08, 0.08),
        ];
        let quads = vec![[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7], [4, 5, 6, 7]];
        Mesh { nodes, quads }
    }

    /// The nodes on the free edge: those of edges that belong to one element only.
    pub fn boundary_nodes(&self) -> Vec<usize> {
        let mut count = std::collections::BTreeMap::new();
        for q in &self.quads {
            for k in 0..4 {
                let (a, b) = (q[k], q[(k + 1) % 4]);
                *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        let mut nodes: Vec<usize> = count.iter().filter(|(_, &c)| c == 1).flat_map(|(&(a, b), _)| [a, b]).collect();
        nodes.sort_unstable();
        nodes.dedup();
        nodes
    }

    /// Indices of the nodes for which `pred` holds.
    pub fn select(&self, pred: impl Fn(&Vector3<f64>) -> bool) -> Vec<usize> {
        (0..self.nodes.len()).filter(|&i| pred(&self.nodes[i])).collect()
    }
}
