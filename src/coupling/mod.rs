//! The Euler–Lagrange porous coupling (paper section 3, Eq 18–21).
//!
//! Contract. Each coupled structure node `s` (the slave) is paired with a master point: the fluid
//! particle at the same place, inside a fluid element, with velocity and mass interpolated from the
//! element's 8 nodes by the trilinear shape functions `Nᵢ`. Per step, before either side updates
//! its velocities, with the positions at tⁿ and the latest velocities of each side (the shell's
//! half-step velocities, the fluid's nodal velocities after its last remap):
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
//! responds to an impulse J spread as Nᵢ J with 1/m_f = Σ Nᵢ² / mᵢ, and pairs that share fluid
//! nodes share their mass; that is the mass the stability limit, the implicit drag and the wall
//! use (closures C15).

pub mod fluid;
pub mod geometry;
pub mod part;

use crate::porous::PorousLayer;
use crate::scene::DragUpdate;
use crate::shell::Shell;
use nalgebra::Vector3;

/// The fluid side as the coupling sees it: master points, nodal velocities and masses, and a place
/// to add nodal forces for the coming step.
pub trait Medium {
    /// The nodes and shape-function weights Nᵢ of the fluid element holding `x`; None outside.
    fn master(&self, x: &Vector3<f64>) -> Option<([usize; 8], [f64; 8])>;
    /// Latest velocity of a fluid node (after the last step's remap) [m/s].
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
    /// A wall that lets no fluid through, acting once n_s · d < 0: the impulse that stops the
    /// pair's approach and takes back `factor` of the penetration per step (a penalty with the
    /// stiffness `factor · m_r / Δt²` and critical damping `m_r / Δt`, stable at any Δt).
    Impermeable {
        /// Fraction of the penetration taken back per step, in (0, 1]. Default 0.1.
        #[serde(default = "default_factor")]
        factor: f64,
    },
}

fn default_factor() -> f64 {
    0.1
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
    /// Largest |w| of the active pairs in the last step, and for how many steps in a row it grew
    /// while Δt was above the explicit drag limit (the signature of the drag's instability).
    pub max_w: f64,
    pub growing: usize,
    /// The smallest explicit limit 2 m_r / k of the active pairs in the last step [s].
    pub last_limit: f64,
}

/// One structure node's pair data for a step.
struct Pair {
    /// Distinct fluid nodes of the master element (`count` of them) and their weights.
    nodes: [usize; 8],
    weights: [f64; 8],
    count: usize,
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
            max_w: 0.0,
            growing: 0,
            last_limit: f64::INFINITY,
        }
    }

    /// The located pairs of a step, with the fluid nodes' total weights W_i = Σ_s N_is (one
    /// entry per distinct node: a periodic element may list a node twice) and each pair's reduced
    /// mass 1/m_r = 1/m_s + Σ_i N_is W_i / m_i. For a lone pair this is Σ N²/m (the master
    /// point's own inertia); pairs sharing fluid nodes share their mass (closures C15).
    fn pairs(&self, shell: &Shell, medium: &dyn Medium) -> Vec<Option<Pair>> {
        let (normals, areas) = geometry::normals_and_areas(shell);
        let mut pairs: Vec<Option<Pair>> = (0..shell.x.len())
            .map(|s| {
                let (nodes, weights) = medium.master(&shell.x[s])?;
                let (mut n, mut w) = ([usize::MAX; 8], [0.0; 8]);
                let mut k = 0;
                for j in 0..8 {
                    match n[..k].iter().position(|&m| m == nodes[j]) {
                        Some(i) => w[i] += weights[j],
                        None => {
                            (n[k], w[k]) = (nodes[j], weights[j]);
                            k += 1;
                        }
                    }
                }
                let v_f: Vector3<f64> = (0..k).map(|i| medium.velocity(n[i]) * w[i]).sum();
                let (v_rel, normal, area) = (shell.v[s] - v_f, normals[s], areas[s]);
                Some(Pair { nodes: n, weights: w, count: k, v_rel, normal, area, reduced_mass: 0.0 })
            })
            .collect();
        let mut total = std::collections::BTreeMap::new();
        for p in pairs.iter().flatten() {
            for i in 0..p.count {
                *total.entry(p.nodes[i]).or_insert(0.0) += p.weights[i];
            }
        }
        for (s, p) in pairs.iter_mut().enumerate() {
            if let Some(p) = p {
                let inv_mf: f64 =
                    (0..p.count).map(|i| p.weights[i] * total[&p.nodes[i]] / medium.mass(p.nodes[i])).sum();
                // The structure node's inverse mass along the normal: a translation it is held in
                // does not move, so it counts as infinitely heavy in that direction.
                let fix = &shell.fixity[s];
                let free_n2: f64 = (0..3).filter(|&k| !fix[k]).map(|k| p.normal[k] * p.normal[k]).sum();
                let inv_ms = free_n2 / shell.mass[s];
                p.reduced_mass = 1.0 / (inv_ms + inv_mf);
            }
        }
        pairs
    }

    /// The explicit stability limit of the drag, min over pairs of 2 m_r / k with
    /// k = A e (a + 2b|w|) (∞ for the implicit update, which has none).
    pub fn stable_dt(&self, shell: &Shell, medium: &dyn Medium) -> f64 {
        if self.update == DragUpdate::Implicit || !matches!(self.law, Law::Porous) {
            return f64::INFINITY;
        }
        self.pairs(shell, medium)
            .into_iter()
            .flatten()
            .map(|p| {
                let w = p.v_rel.dot(&p.normal);
                2.0 * p.reduced_mass / self.layer.drag_stiffness(w, p.area)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Steps 1–4 of the module doc for a step of length `dt`: updates the penetration depths and
    /// adds the coupling forces to the shell's force buffer and to the fluid.
    pub fn apply(&mut self, dt: f64, shell: &mut Shell, medium: &mut dyn Medium) {
        self.outside = 0;
        self.force_on_fluid = Vector3::zeros();
        let (mut max_w, mut limit) = (0.0_f64, f64::INFINITY);
        for (s, p) in self.pairs(shell, medium).into_iter().enumerate() {
            let Some(p) = p else {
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
                    // f64::max drops a NaN; keep it, so the diagnosis sees it.
                    max_w = if w.is_nan() || max_w.is_nan() { f64::NAN } else { max_w.max(w.abs()) };
                    limit = limit.min(2.0 * p.reduced_mass / self.layer.drag_stiffness(w, p.area));
                    p.normal * self.normal_force(w, p.area, p.reduced_mass, dt)
                }
                Law::Impermeable { factor } => {
                    // The impulse that leaves the pair moving apart at the rate that removes the
                    // fraction `factor` of the penetration per step: w⁺ = −factor d_n/Δt, i.e.
                    // F_n = m_r (w + factor d_n/Δt)/Δt on the fluid; it only ever pushes (F_n ≤ 0).
                    let (w, dn) = (p.v_rel.dot(&p.normal), p.normal.dot(&self.depth[s]));
                    let f_n = (p.reduced_mass * (w + factor * dn / dt) / dt).min(0.0);
                    self.active[s] = penetrated && f_n < 0.0;
                    if !self.active[s] {
                        continue;
                    }
                    p.normal * f_n
                }
            };
            shell.force_buffer[s] -= f; // Eq 20
            for k in 0..p.count {
                medium.add_force(p.nodes[k], f * p.weights[k]); // Eq 21
            }
            self.force_on_fluid += f;
        }
        let above = self.update == DragUpdate::Explicit && dt > limit;
        self.growing = if above && max_w > self.max_w { self.growing + 1 } else { 0 };
        (self.max_w, self.last_limit) = (max_w, limit);
    }

    /// The drag's instability, caught: |w| grew for three steps in a row with Δt above the explicit
    /// limit. Returns the diagnosis.
    pub fn diagnose(&self, dt: f64) -> Option<String> {
        (self.growing >= 3 || !self.max_w.is_finite()).then(|| {
            format!(
                "coupling: the relative normal velocity grew to {:.4e} m/s over {} steps; dt = {dt:.4e} s is above the \
                 explicit Ergun drag limit 2 m_r/k = {:.4e} s (k = A e (a + 2b|w|)); lower run.safety or run.dt, or use \
                 coupling.drag_update = \"implicit\"",
                self.max_w, self.growing, self.last_limit
            )
        })
    }

    /// The normal force on the fluid [N] for the relative normal velocity `w`.
    /// Explicit: Eq 19 at `w`. Implicit: the impulse that takes the pair's relative velocity from
    /// `w` to `w⁺` solving `m_r (w⁺ − w) = −Δt A e (a w⁺ + b w⁺|w⁺|)` (backward Euler, one
    /// quadratic), spread over the step: `m_r (w − w⁺) / Δt`. It never reverses `w` and is stable
    /// at any Δt; being equal and opposite, it conserves momentum exactly.
    pub fn normal_force(&self, w: f64, area: f64, reduced_mass: f64, dt: f64) -> f64 {
        match self.update {
            // Eq 19 over the thickness and the area: the normal component of force_on_fluid.
            DragUpdate::Explicit => area * self.layer.pressure_drop(w),
            DragUpdate::Implicit => {
                let u_next = self.layer.backward_euler_speed(w.abs(), area, reduced_mass, dt);
                reduced_mass * (w.abs() - u_next).copysign(w) / dt
            }
        }
    }
}
