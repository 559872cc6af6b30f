//! The Euler–Lagrange porous coupling (paper section 3, Eq 18–21).
//!
//! Contract. Each coupled structure node `s` (the slave) is paired with a master point: the fluid
//! particle at the same place, inside a fluid element, with velocity and mass interpolated from the
//! element's 8 nodes by the trilinear shape functions `Nᵢ`. Per step, before either side updates
//! its velocities, with the latest velocities (tⁿ⁻½) and positions (tⁿ):
//! 1. v_rel = v_s − Σ Nᵢ vᵢ, and the penetration of Eq 18, d ← d + v_rel Δt;
//! 2. the pair is active when `n_s · d < 0` (the paper's rule; the fluid has overtaken the fabric
//!    along n_s) or always (the two-sided variant), see [`Sides`];
//! 3. the porous force on the fluid, Eq 19 over the thickness and the node's area,
//!    F = A e (a w + b w|w|) n_s with w = v_rel · n_s (explicit), or the impulse of the implicit
//!    update ([`DragUpdate::Implicit`]);
//! 4. the structure node receives −F (Eq 20) and fluid node i receives Nᵢ F (Eq 21).
//!
//! Since Σ Nᵢ = 1 the forces sum to zero: the coupling exchanges momentum and never makes it.
//! Masses: the paper interpolates the master mass as Σ Nᵢ mᵢ; the velocity of the master point
//! responds to an impulse J spread as Nᵢ J with 1/m_f = Σ Nᵢ² / mᵢ, which is the mass the
//! stability limit and the implicit update use (closures: coupling masses).

pub mod geometry;

use crate::porous::PorousLayer;
use crate::scene::DragUpdate;
use crate::shell::Shell;
use nalgebra::Vector3;

/// The fluid side as the coupling sees it: master points, nodal velocities and masses, and a place
/// to add nodal forces for the coming step.
pub trait Medium {
    /// The nodes and shape-function weights Nᵢ of the fluid element holding `x`; None outside.
    fn master(&self, x: &Vector3<f64>) -> Option<([usize; 8], [f64; 8])>;
    /// Latest velocity of a fluid node (tⁿ⁻½ at the start of a step) [m/s].
    fn velocity(&self, node: usize) -> Vector3<f64>;
    /// Lumped mass of a fluid node [kg].
    fn mass(&self, node: usize) -> f64;
    /// Adds a force [N] to a fluid node for the coming step.
    fn add_force(&mut self, node: usize, f: Vector3<f64>);
}

/// Which side of the fabric the coupling acts on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sides {
    /// The paper's rule: active once n_s · d < 0, i.e. for flow crossing the fabric along +n_s.
    /// Orient the shell's normals downstream.
    #[default]
    One,
    /// Always active: a fabric open to flow from both sides (the signed law opposes either).
    Two,
}

/// What the coupling does at a node.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum Law {
    /// The fabric lets fluid through against the Ergun law.
    Porous,
    /// A wall that lets no fluid through: a penalty on the penetration depth, stiffness
    /// `k = factor · m_r / Δt²` (as explicit contact), acting once n_s · d < 0.
    Impermeable { factor: f64 },
}

/// A coupling between one shell part and the fluid.
#[derive(Debug, Clone)]
pub struct Coupling {
    pub layer: PorousLayer,
    pub update: DragUpdate,
    pub sides: Sides,
    pub law: Law,
    /// Penetration depth d of each shell node (Eq 18) [m].
    pub depth: Vec<Vector3<f64>>,
    /// Pairs active in the last step.
    pub active: Vec<bool>,
    /// Structure nodes outside the fluid grid in the last step (they are not coupled).
    pub outside: usize,
    /// Total force on the fluid in the last step [N].
    pub force_on_fluid: Vector3<f64>,
}

/// One structure node's pair data for a step.
struct Pair {
    nodes: [usize; 8],
    weights: [f64; 8],
    v_rel: Vector3<f64>,
    normal: Vector3<f64>,
    area: f64,
    reduced_mass: f64,
}

impl Coupling {
    pub fn new(layer: PorousLayer, update: DragUpdate, sides: Sides, law: Law, nodes: usize) -> Self {
        Self {
            layer,
            update,
            sides,
            law,
            depth: vec![Vector3::zeros(); nodes],
            active: vec![false; nodes],
            outside: 0,
            force_on_fluid: Vector3::zeros(),
        }
    }

    fn pair(
        &self,
        s: usize,
        shell: &Shell,
        medium: &dyn Medium,
        normals: &[Vector3<f64>],
        areas: &[f64],
    ) -> Option<Pair> {
        let (nodes, weights) = medium.master(&shell.x[s])?;
        let mut v_f = Vector3::zeros();
        let mut inv_mf = 0.0;
        for k in 0..8 {
            v_f += medium.velocity(nodes[k]) * weights[k];
            inv_mf += weights[k] * weights[k] / medium.mass(nodes[k]);
        }
        let reduced_mass = 1.0 / (1.0 / shell.mass[s] + inv_mf);
        Some(Pair { nodes, weights, v_rel: shell.v[s] - v_f, normal: normals[s], area: areas[s], reduced_mass })
    }

    /// The explicit stability limit of the drag, min over pairs of 2 m_r / k with
    /// k = A e (a + 2b|w|) (∞ for the implicit update, which has none).
    pub fn stable_dt(&self, shell: &Shell, medium: &dyn Medium) -> f64 {
        if self.update == DragUpdate::Implicit || !matches!(self.law, Law::Porous) {
            return f64::INFINITY;
        }
        let (normals, areas) = geometry::normals_and_areas(shell);
        (0..shell.x.len())
            .filter_map(|s| self.pair(s, shell, medium, &normals, &areas))
            .map(|p| {
                let w = p.v_rel.dot(&p.normal);
                2.0 * p.reduced_mass / self.layer.drag_stiffness(w, p.area)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Steps 1–4 of the module doc for a step of length `dt`: updates the penetration depths and
    /// adds the coupling forces to the shell's force buffer and to the fluid.
    pub fn apply(&mut self, dt: f64, shell: &mut Shell, medium: &mut dyn Medium) {
        let (normals, areas) = geometry::normals_and_areas(shell);
        self.outside = 0;
        self.force_on_fluid = Vector3::zeros();
        for s in 0..shell.x.len() {
            let Some(p) = self.pair(s, shell, medium, &normals, &areas) else {
                self.outside += 1;
                self.active[s] = false;
                continue;
            };
            // Eq 18 with the latest relative velocity.
            self.depth[s] += p.v_rel * dt;
            let penetrated = p.normal.dot(&self.depth[s]) < 0.0;
            let f = match self.law {
                Law::Porous => {
                    self.active[s] = penetrated || self.sides == Sides::Two;
                    if !self.active[s] {
                        continue;
                    }
                    let w = p.v_rel.dot(&p.normal);
                    p.normal * self.normal_force(w, p.area, p.reduced_mass, dt)
                }
                Law::Impermeable { factor } => {
                    self.active[s] = penetrated;
                    if !penetrated {
                        continue;
                    }
                    // Pushes the fluid out along −n_s by its penetration (F on the fluid).
                    p.normal * (factor * p.reduced_mass / (dt * dt) * p.normal.dot(&self.depth[s]))
                }
            };
            shell.force_buffer[s] -= f; // Eq 20
            for k in 0..8 {
                medium.add_force(p.nodes[k], f * p.weights[k]); // Eq 21
            }
            self.force_on_fluid += f;
        }
    }

    /// The normal force on the fluid [N] for the relative normal velocity `w`.
    /// Explicit: Eq 19 at `w`. Implicit: the impulse that takes the pair's relative velocity from
    /// `w` to `w⁺` solving `m_r (w⁺ − w) = −Δt A e (a w⁺ + b w⁺|w⁺|)` (backward Euler, one
    /// quadratic), spread over the step: `m_r (w − w⁺) / Δt`. It never reverses `w` and is stable
    /// at any Δt; being equal and opposite, it conserves momentum exactly.
    pub fn normal_force(&self, w: f64, area: f64, reduced_mass: f64, dt: f64) -> f64 {
        match self.update {
            DragUpdate::Explicit => area * self.layer.pressure_drop(w),
            DragUpdate::Implicit => {
                let c = area * self.layer.thickness / reduced_mass;
                let (alpha, beta) = (c * self.layer.law.a, c * self.layer.law.b);
                let (u, q) = (w.abs(), 1.0 + alpha * dt);
                let u_next = 2.0 * u / (q + (q * q + 4.0 * beta * dt * u).sqrt());
                reduced_mass * (u - u_next).copysign(w) / dt
            }
        }
    }
}
