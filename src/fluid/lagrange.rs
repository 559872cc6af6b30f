//! Lagrangian phase (Eq 8–11): forces, central-difference velocity update, density and energy.
//!
//! Contract:
//! - In: ρ, e, p at element centres (time n), v at nodes (time n), external nodal forces.
//! - Forces (Eq 8, one-point quadrature): F_a = V S ∇N_a with S = (p^{n+½} + q) I − τ(vⁿ), plus
//!   the Flanagan–Belytschko viscous hourglass force −a_h Σ_α Γ_αa h_α, a_h = Q_hg ρ V^{2/3} c / 4,
//!   h_α = Σ_a Γ_αa v_a. Sign: a force on a node is positive along +axis.
//! - p^{n+½} comes from a predictor (as CloverLeaf): ρ and e advanced over Δt/2 with vⁿ.
//! - v^{n+1} = vⁿ + Δt F / m (explicit central difference for the split step).
//! - Fixed-grid form of Eq 10–11: the Lagrangian volume is V_L = V + Σ_faces Δt A v̄·n with
//!   v̄ = (vⁿ + v^{n+1})/2 averaged over the 4 face nodes; J = V_L / V and ρ_L = ρ₀ / J.
//!   This is the exact volume of the moved box to first order in Δt ∇v and, above all, exactly
//!   the volume the advection phase remaps through the fixed faces.
//! - Eq 9: m Δe = −(p^{n+½} + q) ΔV + Δt V τ:∇v̄ + Δt Σ_α a_h h_α(vⁿ)·h_α(v̄) (+ source). The
//!   forces' work Σ F·v̄ Δt is exactly the opposite, so the phase conserves total energy.
//! - Body sources act on the moving material: they are evaluated at t + Δt/2 at the point the
//!   node (element centre) has reached then, x + v Δt/2. Evaluating them at the fixed grid point
//!   instead makes the split scheme first order (seen in the manufactured-solution test).

use super::stress::{
    artificial_viscosity, from_sign_coefficients, sign_sums, viscosity_length, viscous_power, viscous_stress,
};

/// Index in the `sign_sums` patterns of the hourglass base vectors Γ₁…Γ₄ of `stress::HOURGLASS`.
const HG_PATTERN: [usize; 4] = [6, 5, 3, 7];
use super::grid::NodeRows;
use super::timing::add_since;
use super::{Fluid, Source};
use std::time::Instant;

impl Fluid {
    /// Step 1: nodal masses and internal forces (Eq 5, 8, q, hourglass) from the state at time n;
    /// predictor pressure p^{n+½}. Energy sources enter the predictor.
    ///
    /// > **F**ₐ = V S ∇Nₐ \[N\],  S = (p^{n+½} + q) I − τ(vⁿ),  τ = μ (∇v + ∇vᵀ) (Eq 5)
    ///
    /// with one-point quadrature (∇Nₐ at the element centre), the artificial viscosity q (C17) and
    /// the hourglass force fₐ = −a_h Σ_α Γ_αa h_α (`spec/fluid.md`).
    pub fn lagrange_forces(&mut self, dt: f64, source: Option<&dyn Source>) {
        let t0 = Instant::now();
        self.stable = None;
        let g = &self.grid;
        let vol = g.volume();
        let v8 = 0.125 * vol;
        let aq = [0.25 * g.face_area(0), 0.25 * g.face_area(1), 0.25 * g.face_area(2)];
        let inv4h = [0.25 / g.h[0], 0.25 / g.h[1], 0.25 / g.h[2]];
        let h = g.h;
        let gas = self.gas;
        let t_half = self.time + 0.5 * dt;
        let (mu, c_lin, c_quad, c_hg) = (self.mu, self.c_lin, self.c_quad, self.c_hg);
        let hg_scale = 0.25 * c_hg * vol.powf(2.0 / 3.0);
        let [nx, ny, nz] = g.n;
        let px = &g.plane[0];
        self.force.fill([0.0; 4]);
        self.t_bc = self.time + dt;
        let fm = &mut self.force;
        for k in 0..nz {
            for j in 0..ny {
                // Rather than Grid::element_nodes per element (its map over offsets cost 30 % of
                // the Lagrangian phase): the row's nodes, and v sliding along it.
                let rows = g.node_rows(j, k);
                let mut lo = rows.face3(px[0], &self.v);
                for i in 0..nx {
                    let el = i + nx * (j + ny * k);
                    let nodes = rows.nodes(px[i], px[i + 1]);
                    let hi = rows.face3(px[i + 1], &self.v);
                    let vl = NodeRows::hex3(&lo, &hi);
                    lo = hi;
                    // All sign-pattern sums at once: gradient (patterns x, y, z) and hourglass.
                    let t = [sign_sums(&vl[0]), sign_sums(&vl[1]), sign_sums(&vl[2])];
                    let mut l = [[0.0; 3]; 3];
                    for c in 0..3 {
                        for d in 0..3 {
                            l[c][d] = t[c][1 << d] * inv4h[d];
                        }
                    }
                    let div = l[0][0] + l[1][1] + l[2][2];
                    let rho = self.rho[el];
                    let p = self.p[el];
                    let cs = self.gas.sound_speed(rho, p);
                    let q = artificial_viscosity(rho, cs, div, viscosity_length(&l, h), c_lin, c_quad);
                    // Predictor over Δt/2 with vⁿ: ρ^{n+½} V^{n+½} = ρ V, Eq 9 with p + q.
                    let m = rho * vol;
                    let dv_half = 0.5 * dt * vol * div;
                    let mut e_half = self.e[el] - (p + q) * dv_half / m;
                    if let Some(s) = source {
                        e_half += 0.5 * dt * s.energy(g.element_centre(el), t_half) / rho;
                    }
                    let p_half = gas.pressure(m / (vol + dv_half), e_half);
                    // S = (p + q) I − τ; w_cd = S_cd A_d / 4; F_a,c = Σ_d w_cd s_da.
                    let pq = p_half + q;
                    self.pq_half[el] = pq;
                    let mut w = [[pq * aq[0], 0.0, 0.0], [0.0, pq * aq[1], 0.0], [0.0, 0.0, pq * aq[2]]];
                    if mu > 0.0 {
                        let tau = viscous_stress(mu, &l);
                        self.tau[el] = tau;
                        let t = [[tau[0], tau[3], tau[5]], [tau[3], tau[1], tau[4]], [tau[5], tau[4], tau[2]]];
                        for c in 0..3 {
                            for d in 0..3 {
                                w[c][d] -= t[c][d] * aq[d];
                            }
                        }
                    }
                    let mut hh = [0.0; 12];
                    if c_hg > 0.0 {
                        let ah = hg_scale * rho * cs;
                        for al in 0..4 {
                            for c in 0..3 {
                                hh[3 * al + c] = ah * t[c][HG_PATTERN[al]];
                            }
                        }
                        // Only a_h is kept for the energy of `lagrange_volumes`, which rebuilds
                        // h_α(v⁰) from v⁰: 8 bytes per element instead of 96 (issue 13's memory:
                        // −78 MB at 96³ for ~4 % more instructions per step, callgrind).
                        self.hg[el] = ah;
                    }
                    // F_a,c = Σ_d w_cd s_da − Σ_α hh_αc Γ_αa, as pattern coefficients.
                    let mut f = [[0.0; 8]; 3];
                    for c in 0..3 {
                        let coef = [0.0, w[c][0], w[c][1], -hh[6 + c], w[c][2], -hh[3 + c], -hh[c], -hh[9 + c]];
                        f[c] = from_sign_coefficients(&coef);
                    }
                    let me = rho * v8;
                    for a in 0..8 {
                        let t = &mut fm[nodes[a]];
                        t[0] += f[0][a];
                        t[1] += f[1][a];
                        t[2] += f[2][a];
                        t[3] += me;
                    }
                }
            }
        }
        for (m, fm) in self.mass.iter_mut().zip(&self.force) {
            *m = fm[3];
        }
        add_since(&mut self.timing.forces, t0);
    }

    /// Step 2: external, outflow-traction and source forces; Eq 8 by central differences,
    ///
    /// > v^{n+1} = vⁿ + Δt **F** / m \[m/s\]
    ///
    /// then velocity boundary conditions (Eq 6, walls). Clears the external force buffer. (v̄ =
    /// (vⁿ + v^{n+1})/2 is formed from v⁰ and v where the next phase needs it.)
    pub fn lagrange_velocities(&mut self, dt: f64, source: Option<&dyn Source>) {
        let t0 = Instant::now();
        self.stable = None;
        for &(n, f) in &self.outflow_force {
            for c in 0..3 {
                self.force[n][c] += f[c];
            }
        }
        if let Some(s) = source {
            let t_half = self.time + 0.5 * dt;
            for n in 0..self.grid.num_nodes() {
                // The material point at t + Δt/2 (the Lagrangian mesh moves with the gas).
                let x0 = self.grid.node_position(n);
                let x = [0, 1, 2].map(|c| x0[c] + 0.5 * dt * self.v[c][n]);
                let f = s.momentum(x, t_half);
                let vol_n = self.node_volume(n);
                for c in 0..3 {
                    self.force[n][c] += f[c] * vol_n;
                }
            }
        }
        // One pass over the nodes for all three components (the force entry of a node is read
        // once), zipped so that no index is checked.
        let [vx, vy, vz] = &mut self.v;
        let [v0x, v0y, v0z] = &mut self.v0;
        let nodes = vx.iter_mut().zip(vy.iter_mut()).zip(vz.iter_mut());
        let starts = v0x.iter_mut().zip(v0y.iter_mut()).zip(v0z.iter_mut());
        if self.ext[0].is_empty() {
            // No external force was ever added: F + 0 (the same sum, signed zeros included).
            for ((((x, y), z), ((x0, y0), z0)), fm) in nodes.zip(starts).zip(&self.force) {
                advance([x, y, z], [x0, y0, z0], fm, [0.0; 3], dt);
            }
        } else {
            let [ex, ey, ez] = &mut self.ext;
            let exts = ex.iter_mut().zip(ey.iter_mut()).zip(ez.iter_mut());
            for (((((x, y), z), ((x0, y0), z0)), ((fx, fy), fz)), fm) in nodes.zip(starts).zip(exts).zip(&self.force) {
                advance([x, y, z], [x0, y0, z0], fm, [*fx, *fy, *fz], dt);
                (*fx, *fy, *fz) = (0.0, 0.0, 0.0);
            }
        }
        self.apply_velocity_bcs(false);
        add_since(&mut self.timing.velocities, t0);
    }
}

/// v⁰ and v̄ = (v⁰ + v)/2 on node plane `x` of `rows`, sliding along them as in the forces.
/// Written out, no `array::map`: whether the maps were inlined changed with unrelated code
/// elsewhere in the crate, and when they were not (main at 982533c: calls and copies per
/// element) `lagrange_volumes` took 2.5× the time at 96³ (spec/performance.md). A function
/// forced inline rather than a closure: the closure was left out of line (a call per element,
/// its 192 B result through memory; callgrind, bench_box 32³).
#[inline(always)]
fn faces_v0_mid(rows: &NodeRows, x: usize, v0: &[Vec<f64>; 3], v: &[Vec<f64>; 3]) -> ([[f64; 4]; 3], [[f64; 4]; 3]) {
    let f0 = rows.face3(x, v0);
    let f1 = rows.face3(x, v);
    let fb = [mid4(&f0[0], &f1[0]), mid4(&f0[1], &f1[1]), mid4(&f0[2], &f1[2])];
    (f0, fb)
}

/// (a + b)/2 of four values: v̄ on a face from v⁰ and v.
#[inline(always)]
fn mid4(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2]), 0.5 * (a[3] + b[3])]
}

/// Eq 8 at one node: v⁰ ← v, v ← v + Δt (F + F_ext) / m (`fm` = [F, m] as assembled).
#[inline(always)]
fn advance(v: [&mut f64; 3], v0: [&mut f64; 3], fm: &[f64; 4], ext: [f64; 3], dt: f64) {
    for c in 0..3 {
        *v0[c] = *v[c];
        *v[c] += dt * (fm[c] + ext[c]) / fm[3];
    }
}

impl Fluid {
    /// Step 3: volume swept through every fixed face, Δt A v̄·n (the Eulerian simplification), then
    ///
    /// > J = V_L / V,  ρ_L = ρ V / V_L (Eq 10–11),
    /// > m Δe = −(p^{n+½} + q) ΔV + Δt V τ(vⁿ) : ∇v̄ + Δt Σ a_h h(vⁿ)·h(v̄) (Eq 9) \[J\]
    ///
    /// which is exactly minus the work of the step's forces, so the phase conserves total energy.
    pub fn lagrange_volumes(&mut self, dt: f64, source: Option<&dyn Source>) {
        let t0 = Instant::now();
        self.stable = None;
        let g = &self.grid;
        let [nx, ny, nz] = g.n;
        let vol = g.volume();
        let inv4h = [0.25 / g.h[0], 0.25 / g.h[1], 0.25 / g.h[2]];
        let t_half = self.time + 0.5 * dt;
        let px = &g.plane[0];
        let [fxv, fyv, fzv] = &mut self.vol_flux;
        let sa = [0, 1, 2].map(|d| 0.25 * dt * g.face_area(d));
        let need_grad = self.mu > 0.0 || self.c_hg > 0.0;
        for k in 0..nz {
            for j in 0..ny {
                let rows = g.node_rows(j, k);
                let mut lo = faces_v0_mid(&rows, px[0], &self.v0, &self.v);
                for i in 0..nx {
                    let el = i + nx * (j + ny * k);
                    let hi = faces_v0_mid(&rows, px[i + 1], &self.v0, &self.v);
                    let vl = NodeRows::hex3(&lo.1, &hi.1);
                    let vl0 = NodeRows::hex3(&lo.0, &hi.0);
                    // The volume Δt A v̄_d swept through each of the element's six faces (the
                    // average of its 4 nodes, summed in the order of the face's own node lists);
                    // each element stores its low faces, the last of a line its high face too.
                    // A face is computed by both its elements, identically: one pass fewer.
                    let (vx, vy, vz) = (&vl[0], &vl[1], &vl[2]);
                    let fx = [sa[0] * (vx[0] + vx[3] + vx[4] + vx[7]), sa[0] * (vx[1] + vx[2] + vx[5] + vx[6])];
                    let fy = [sa[1] * (vy[0] + vy[1] + vy[4] + vy[5]), sa[1] * (vy[3] + vy[2] + vy[7] + vy[6])];
                    let fz = [sa[2] * (vz[0] + vz[1] + vz[3] + vz[2]), sa[2] * (vz[4] + vz[5] + vz[7] + vz[6])];
                    lo = hi;
                    let fxl = i + (nx + 1) * (j + ny * k);
                    let fyl = i + nx * (j + (ny + 1) * k);
                    fxv[fxl] = fx[0];
                    fyv[fyl] = fy[0];
                    fzv[el] = fz[0];
                    if i + 1 == nx {
                        fxv[fxl + 1] = fx[1];
                    }
                    if j + 1 == ny {
                        fyv[fyl + nx] = fy[1];
                    }
                    if k + 1 == nz {
                        fzv[el + nx * ny] = fz[1];
                    }
                    let net = (fx[1] - fx[0]) + (fy[1] - fy[0]) + (fz[1] - fz[0]);
                    let mut work = -self.pq_half[el] * net;
                    if need_grad {
                        // The v̄ sums: formed by the viscous branch and handed on, else by the
                        // hourglass alone (which reads 4 of the 8 patterns). Formed once before
                        // both, the gradient's sums were computed for the inviscid runs too;
                        // formed in each branch, twice for viscous ones (callgrind).
                        let tv = if self.mu > 0.0 {
                            let t = [sign_sums(&vl[0]), sign_sums(&vl[1]), sign_sums(&vl[2])];
                            let mut l = [[0.0; 3]; 3];
                            for c in 0..3 {
                                for d in 0..3 {
                                    l[c][d] = t[c][1 << d] * inv4h[d];
                                }
                            }
                            work += dt * vol * viscous_power(&self.tau[el], &l);
                            Some(t)
                        } else {
                            None
                        };
                        if self.c_hg > 0.0 {
                            // a_h h_α(v⁰) exactly as `lagrange_forces` formed it.
                            let ah = self.hg[el];
                            let t = tv.unwrap_or_else(|| [sign_sums(&vl[0]), sign_sums(&vl[1]), sign_sums(&vl[2])]);
                            let t0 = [sign_sums(&vl0[0]), sign_sums(&vl0[1]), sign_sums(&vl0[2])];
                            let mut wh = 0.0;
                            for al in 0..4 {
                                for c in 0..3 {
                                    wh += (ah * t0[c][HG_PATTERN[al]]) * t[c][HG_PATTERN[al]];
                                }
                            }
                            work += dt * wh;
                        }
                    }
                    if let Some(s) = source {
                        // Evaluated where the element's material is at t + Δt/2.
                        let nodes = g.element_nodes(el);
                        let x0 = g.element_centre(el);
                        let x = [0, 1, 2].map(|c| {
                            let vb: f64 = nodes.iter().map(|&n| 0.5 * (self.v0[c][n] + self.v[c][n])).sum();
                            x0[c] + 0.5 * dt * 0.125 * vb
                        });
                        work += dt * vol * s.energy(x, t_half);
                    }
                    let m = self.rho[el] * vol;
                    self.e[el] += work / m;
                    self.rho[el] = m / (vol + net);
                }
            }
        }
        add_since(&mut self.timing.volumes, t0);
    }
}
