//! What the channel test of the paper (section 4.2, Table 1) measures on a porous membrane in a
//! fluid: the permeability velocity through the deformed membrane, the pressure drop across it,
//! the force over the channel's section, the Ergun law at that velocity, and the mass fluxes
//! through the fluid's open faces. A function of the coupling, the shell and the fluid state only
//! (no history), so that it moves with them (spec/cases.md, "Measurements").

use super::{geometry, Coupling, Medium};
use crate::fluid::{BoundarySpec, Fluid};
use crate::shell::Shell;
use nalgebra::Vector3;

/// The quantities of [`Membrane::row`], with units; the columns carry the coupling's name in front
/// (`membrane_flow_pressure_drop [Pa]`, spec/scene-format.md "Column names").
pub const COLUMNS: [&str; 14] = [
    "permeability_velocity [m/s]",
    "permeability_velocity_mass [m/s]",
    "pressure_drop [Pa]",
    "force_over_section [Pa]",
    "drag_over_area [Pa]",
    "ergun_at_permeability_velocity [Pa]",
    "area [m^2]",
    "mass_flux_in [kg/s]",
    "mass_flux_out [kg/s]",
    "projected_area [m^2]",
    "ergun_nodal_over_section [Pa]",
    "permeability_velocity_spread [m/s]",
    "sweeps [-]",
    "permeability_velocity_drag [m/s]",
];

/// One measurement of the membrane in the flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Membrane {
    /// Σ Aᵢ nᵢ·(v_f(xᵢ) − vᵢ) / Σ Aᵢ over the nodes inside the fluid: the volume flux through the
    /// deformed membrane over its deformed area, the relative velocity of Eq 18 [m/s].
    pub v_perm: f64,
    /// The outflow's volume flux (mass flux out / ρ of the outflow cells) over the deformed area:
    /// the same velocity from the mass balance [m/s].
    pub v_perm_mass: f64,
    /// Σ Aᵢ (p(xᵢ − δ nᵢ) − p(xᵢ + δ nᵢ)) / Σ Aᵢ, δ = 2 cells: the fluid's own pressure drop
    /// across the membrane, sampled outside the cells that hold its interpolation \[Pa\].
    pub dp: f64,
    /// |F · ẑ_flow| / section area, F the coupling's force on the fluid, ẑ_flow the channel's
    /// axis (the mean normal): the paper's "average pressure on the canopy" \[Pa\].
    pub force_over_section: f64,
    /// |F| / deformed area \[Pa\].
    pub drag_over_area: f64,
    /// e (a v + b v|v|) at `v_perm` (Eq 19, 22) \[Pa\].
    pub ergun: f64,
    /// Deformed area Σ Aᵢ \[m²\].
    pub area: f64,
    /// Mass entering through the open faces [kg/s] (> 0).
    pub flux_in: f64,
    /// Mass leaving through the open faces [kg/s] (> 0).
    pub flux_out: f64,
    /// Σ Aᵢ nᵢ·â over the nodes inside the fluid: the nodal vector area along the mean normal, the
    /// section's area for an exact surface that spans it \[m²\].
    pub projected_area: f64,
    /// Σ Aᵢ e φ(wᵢ) nᵢ·â / section, wᵢ = nᵢ·(v_f(xᵢ) − vᵢ): the force the law gives at each node's
    /// own measured relative velocity, over the section. Beside `force_over_section` it separates
    /// the velocities' spread over the membrane (this against `ergun`) from the drag's own update
    /// (the force against this) \[Pa\].
    pub ergun_nodal: f64,
    /// √(Σ Aᵢ (wᵢ − v_perm)² / Σ Aᵢ): how unevenly the fabric lets the flow through [m/s].
    pub spread: f64,
    /// Sweeps of the last implicit solve (C60), a cost figure.
    pub sweeps: f64,
    /// Σ Aᵢ ŵᵢ / Σ Aᵢ over the active pairs, ŵᵢ the velocity at which the law gives the last step's
    /// impulse, e φ(ŵᵢ) = Jᵢ/(Δt Aᵢ): the relative velocity the drag actually acted on (the
    /// implicit drag's end-of-step, Lagrangian one; the explicit drag's start-of-step one) [m/s].
    pub v_drag: f64,
}

impl Membrane {
    pub fn measure(coupling: &Coupling, shell: &Shell, fluid: &Fluid) -> Membrane {
        let (layer, force_on_fluid) = (&coupling.layer, coupling.force_on_fluid);
        let (normals, areas) = geometry::normals_and_areas(shell);
        let g = fluid.grid();
        let delta = 2.0 * g.h.iter().cloned().fold(0.0, f64::max);
        let p_at = |x: Vector3<f64>| fluid.locate([x.x, x.y, x.z]).map(|(e, _)| fluid.pressure()[e]);
        let (mut area, mut flux, mut drop_area, mut drop, mut axis) = (0.0, 0.0, 0.0, 0.0, Vector3::zeros());
        let mut rel = vec![None; shell.x.len()];
        for i in 0..shell.x.len() {
            let (n, a, x) = (normals[i], areas[i], shell.x[i]);
            axis += n * a;
            let Some((nodes, w)) = Medium::master(fluid, &x) else { continue };
            let vf: Vector3<f64> = nodes.iter().zip(w).map(|(&k, wk)| Medium::velocity(fluid, k) * wk).sum();
            area += a;
            rel[i] = Some(n.dot(&(vf - shell.v[i])));
            flux += a * n.dot(&(vf - shell.v[i]));
            if let (Some(pu), Some(pd)) = (p_at(x - delta * n), p_at(x + delta * n)) {
                drop_area += a;
                drop += a * (pu - pd);
            }
        }
        let v_perm = if area > 0.0 { flux / area } else { 0.0 };
        let (flux_in, flux_out, out_volume) = open_face_fluxes(fluid);
        let section = {
            // The section normal to the mean normal: the grid's face area across that axis.
            let d = (0..3).max_by(|&a, &b| axis[a].abs().total_cmp(&axis[b].abs())).unwrap_or(2);
            g.face_area(d) * (g.n[(d + 1) % 3] * g.n[(d + 2) % 3]) as f64
        };
        let ax = if axis.norm() > 0.0 { axis.normalize() } else { Vector3::z() };
        let (mut projected, mut nodal, mut var) = (0.0, 0.0, 0.0);
        let (mut drag_area, mut drag_flux) = (0.0, 0.0);
        for (i, w) in rel.iter().enumerate() {
            let Some(w) = *w else { continue };
            let along = areas[i] * normals[i].dot(&ax);
            projected += along;
            nodal += along * layer.pressure_drop(w);
            var += areas[i] * (w - v_perm).powi(2);
            let j = coupling.impulse.get(i).copied().unwrap_or(0.0);
            if j != 0.0 && coupling.last_dt > 0.0 && areas[i] > 0.0 {
                drag_area += areas[i];
                // J < 0 for flow along +n (w = (v_s − v_f)·n < 0); v_perm counts it positive.
                drag_flux -= areas[i] * layer.permeability_velocity(j / (coupling.last_dt * areas[i]));
            }
        }
        Membrane {
            projected_area: projected,
            ergun_nodal: nodal / section,
            spread: if area > 0.0 { (var / area).sqrt() } else { 0.0 },
            sweeps: coupling.sweeps as f64,
            v_drag: if drag_area > 0.0 { drag_flux / drag_area } else { 0.0 },
            v_perm,
            v_perm_mass: if area > 0.0 { out_volume / area } else { 0.0 },
            dp: if drop_area > 0.0 { drop / drop_area } else { 0.0 },
            force_over_section: force_on_fluid.dot(&ax).abs() / section,
            drag_over_area: if area > 0.0 { force_on_fluid.norm() / area } else { 0.0 },
            ergun: layer.pressure_drop(v_perm),
            area,
            flux_in,
            flux_out,
        }
    }

    pub fn row(&self) -> [f64; 14] {
        [
            self.v_perm,
            self.v_perm_mass,
            self.dp,
            self.force_over_section,
            self.drag_over_area,
            self.ergun,
            self.area,
            self.flux_in,
            self.flux_out,
            self.projected_area,
            self.ergun_nodal,
            self.spread,
            self.sweeps,
            self.v_drag,
        ]
    }
}

/// Mass in, mass out [kg/s] and the volume flux out [m³/s] through the grid's non-periodic,
/// non-wall faces: per boundary face, ρ of its element × the mean outward normal velocity of its
/// four nodes × its area (ρ of the inflow's gas for what enters an inflow face that names it).
fn open_face_fluxes(fluid: &Fluid) -> (f64, f64, f64) {
    let g = fluid.grid();
    let (mut fin, mut fout, mut vout) = (0.0, 0.0, 0.0);
    for d in 0..3 {
        for side in 0..2 {
            let entering = match &fluid.bc[2 * d + side] {
                BoundarySpec::Periodic | BoundarySpec::Wall => continue,
                BoundarySpec::Inflow(i) => i.rho,
                BoundarySpec::Outflow(_) => None,
            };
            let sign = if side == 0 { -1.0 } else { 1.0 };
            let k = if side == 0 { 0 } else { g.n[d] - 1 };
            let (a, b) = ((d + 1) % 3, (d + 2) % 3);
            for ia in 0..g.n[a] {
                for ib in 0..g.n[b] {
                    let mut ijk = [0; 3];
                    (ijk[d], ijk[a], ijk[b]) = (k, ia, ib);
                    let e = g.elem(ijk[0], ijk[1], ijk[2]);
                    // The face's four nodes: the element's nodes on that side.
                    let face_coord = g.origin[d] + g.h[d] * (k + side) as f64;
                    let nodes = g.element_nodes(e);
                    let vn: f64 = nodes
                        .iter()
                        .filter(|&&n| (g.node_position(n)[d] - face_coord).abs() < 1e-9 * g.h[d])
                        .map(|&n| sign * fluid.node_velocity(n)[d])
                        .sum::<f64>()
                        / 4.0;
                    // Gas entering an inflow face carries the inflow's density when it has one.
                    let rho = if vn < 0.0 { entering.unwrap_or(fluid.density()[e]) } else { fluid.density()[e] };
                    let q = rho * vn * g.face_area(d);
                    if q > 0.0 {
                        fout += q;
                        vout += vn * g.face_area(d);
                    } else {
                        fin -= q;
                    }
                }
            }
        }
    }
    (fin, fout, vout)
}
