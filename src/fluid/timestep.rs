//! Stable time step of the fluid: acoustic + flow CFL and the viscous limit.
//!
//! Per element, along every axis d that can carry a wave (see `Grid::is_trivial_axis`):
//! Δt_d = h_d / (Q_d + √(Q_d² + c²) + max_a |v_d,a|), max over the element's nodes, with
//! Q_d = C_l c + β C_q² l max(−div v, 0) + 2ν/h_d, β = [`Q_QUAD_WEIGHT`] = 0.75 (measured, C80,
//! C81).
//! This is LS-DYNA's form of the
//! critical step of a damped explicit element, Δt ≤ (2/ω)(√(1 + ξ²) − ξ): the artificial
//! viscosity and the Newtonian viscosity of Eq 5 both damp, and the longitudinal stress 2μ ∂u/∂x
//! of Eq 5 acts like a linear viscosity with Q = 2ν/h. Without sound (c → 0) it gives the explicit
//! diffusion limit h²/(4ν), the inverse of the largest eigenvalue 8ν/h² of the one-point
//! hexahedron's viscous operator over 2. Named limit: `Flow` when the flow speed exceeds the
//! sound-plus-viscosity term, `Viscous` when 2ν/h_d exceeds c and the artificial-viscosity term,
//! else `Acoustic`. The returned Δt is the raw limit: the run multiplies it by its safety factor.
//! The linear term C_l c is in Q everywhere, not only where div v < 0 (C80): switched on with the
//! sign of div v it made the limit jump by C_l where round-off flips that sign in uniform flow.

use super::grid::NodeRows;
use super::stress::{velocity_gradient, viscosity_length};
use super::Fluid;

/// Which limit sets the stable time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StableLimit {
    /// Sound (plus artificial viscosity) crossing an element.
    Acoustic,
    /// Flow crossing an element faster than sound (advection CFL).
    Flow,
    /// Explicit viscous diffusion.
    Viscous,
}

impl std::fmt::Display for StableLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StableLimit::Acoustic => "acoustic CFL",
            StableLimit::Flow => "flow CFL",
            StableLimit::Viscous => "viscous limit",
        })
    }
}

/// The fluid's stable time step and where it comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StableDt {
    /// Largest stable Δt \[s\] (before any safety factor); `inf` if nothing limits it.
    pub dt: f64,
    /// The limit that sets it.
    pub limit: StableLimit,
    /// The element that sets it.
    pub element: usize,
}

/// β, the weight of the quadratic artificial viscosity in the estimate's Q (C80, C81): 0.75.
/// Measured (tests/fluid_stability.rs, spec/fluid.md "Stable time step"): steps of r × the
/// estimate stay bounded up to r = 1.03 on an acoustic wave (the sharp case, any β) and
/// 1.44–1.84 on the shocked problems (Sod, Toro 123 and 3, Noh, the bench box and the cold, violently
/// moving gas of tests/fluid_remap_positivity.rs); with β = 1 (LS-DYNA's form) 1.61–2.31. β = 0.5
/// was tried and reverted (C80): the cold gas, where the quadratic q dominates Q, went to p < 0
/// in its first step at 0.9 × that estimate.
pub const Q_QUAD_WEIGHT: f64 = 0.75;

impl Fluid {
    /// The stable time step of the current state.
    pub fn stable_dt(&self) -> StableDt {
        let g = &self.grid;
        let active = [0, 1, 2].map(|d| !g.is_trivial_axis(d, &self.bc));
        let inv4h = [0.25 / g.h[0], 0.25 / g.h[1], 0.25 / g.h[2]];
        let cq2 = self.c_quad * self.c_quad;
        // Without viscosity Q_d is one Q for every axis, and on a grid of equal active h_d the
        // element's limit is h / (c_eff + max_d max_a |v_d|) and the grid's h / max_e(that
        // denominator): one square root and no division per element instead of three each (the
        // same Δt to the bit: rounding is monotone, so the largest denominator gives the
        // smallest quotient; the element named is the first with the largest denominator, which
        // differs from the first with the smallest Δt only when two denominators round to one Δt).
        let hs: Vec<f64> = (0..3).filter(|&d| active[d]).map(|d| g.h[d]).collect();
        if self.mu == 0.0 && !hs.is_empty() && hs.iter().all(|&h| h == hs[0]) {
            return self.stable_dt_uniform(hs[0], active, inv4h, cq2);
        }
        self.stable_dt_general(active, inv4h, cq2)
    }

    /// [`Fluid::stable_dt`] element by element and axis by axis (any viscosity and grid).
    fn stable_dt_general(&self, active: [bool; 3], inv4h: [f64; 3], cq2: f64) -> StableDt {
        let g = &self.grid;
        let [nx, ny, nz] = g.n;
        let px = &g.plane[0];
        let mut best = StableDt { dt: f64::INFINITY, limit: StableLimit::Acoustic, element: 0 };
        for k in 0..nz {
            for j in 0..ny {
                // The row's nodes, v sliding along it (as in `lagrange_forces`).
                let rows = g.node_rows(j, k);
                let mut lo = rows.face3(px[0], &self.v);
                for i in 0..nx {
                    let el = i + nx * (j + ny * k);
                    let hi = rows.face3(px[i + 1], &self.v);
                    let vl = NodeRows::hex3(&lo, &hi);
                    lo = hi;
                    self.element_stable_dt(el, &vl, active, inv4h, cq2, &mut best);
                }
            }
        }
        best
    }

    /// [`Fluid::stable_dt`] without viscosity on a grid whose active axes share one h.
    fn stable_dt_uniform(&self, h: f64, active: [bool; 3], inv4h: [f64; 3], cq2: f64) -> StableDt {
        let g = &self.grid;
        let [nx, ny, nz] = g.n;
        let px = &g.plane[0];
        // The largest c_eff + |v_d| so far, its element and whether the flow term dominated.
        let (mut den, mut element, mut flow) = (0.0f64, 0usize, false);
        for k in 0..nz {
            for j in 0..ny {
                let rows = g.node_rows(j, k);
                let mut lo = rows.face3(px[0], &self.v);
                for i in 0..nx {
                    let el = i + nx * (j + ny * k);
                    let hi = rows.face3(px[i + 1], &self.v);
                    let vl = NodeRows::hex3(&lo, &hi);
                    lo = hi;
                    let l = velocity_gradient(&vl, inv4h);
                    let div = l[0][0] + l[1][1] + l[2][2];
                    let rho = self.rho[el];
                    let cs = self.gas.sound_speed(rho, self.p[el]);
                    let q = if div < 0.0 {
                        self.c_lin * cs - Q_QUAD_WEIGHT * cq2 * viscosity_length(&l, g.h) * div
                    } else {
                        self.c_lin * cs
                    };
                    // Q_d = q + 2ν/h_d with ν = μ/ρ = 0: q + 0 as the general form adds it, and
                    // NaN where ρ = 0 as there (0/0: the element is passed over).
                    let qd = if rho == 0.0 { f64::NAN } else { q + 0.0 };
                    let c_eff = qd + (qd * qd + cs * cs).sqrt();
                    let mut vmax = 0.0f64;
                    for d in 0..3 {
                        if active[d] {
                            for x in vl[d] {
                                if x.abs() > vmax {
                                    vmax = x.abs();
                                }
                            }
                        }
                    }
                    let s = c_eff + vmax;
                    if s > den {
                        (den, element, flow) = (s, el, vmax > c_eff);
                    }
                }
            }
        }
        let limit = if flow { StableLimit::Flow } else { StableLimit::Acoustic };
        StableDt { dt: h / den, limit, element }
    }

    /// The stable step of element `el` with nodal velocities `vl`, if below `best`.
    #[inline(always)]
    fn element_stable_dt(
        &self,
        el: usize,
        vl: &[[f64; 8]; 3],
        active: [bool; 3],
        inv4h: [f64; 3],
        cq2: f64,
        best: &mut StableDt,
    ) {
        let g = &self.grid;
        // (Only the diagonal is used; the compiler drops the rest. One square root per
        // element and one division at the end instead of three each measured 15 % slower,
        // in instructions and in paired runs, and was reverted.)
        let l = velocity_gradient(vl, inv4h);
        let div = l[0][0] + l[1][1] + l[2][2];
        let rho = self.rho[el];
        let cs = self.gas.sound_speed(rho, self.p[el]);
        // Continuous in div v (C80): linear term everywhere, quadratic in compression.
        let q = if div < 0.0 {
            self.c_lin * cs - Q_QUAD_WEIGHT * cq2 * viscosity_length(&l, g.h) * div
        } else {
            self.c_lin * cs
        };
        let nu = self.mu / rho;
        for d in 0..3 {
            if !active[d] {
                continue;
            }
            let qv = 2.0 * nu / g.h[d];
            let qd = q + qv;
            let c_eff = qd + (qd * qd + cs * cs).sqrt();
            // A plain comparison rather than f64::max (whose NaN handling cost a third of this
            // kernel, callgrind); the same value, NaN included (it never wins either way).
            let mut vmax = 0.0f64;
            for x in vl[d] {
                if x.abs() > vmax {
                    vmax = x.abs();
                }
            }
            let dt = g.h[d] / (c_eff + vmax);
            if dt < best.dt {
                let limit = if vmax > c_eff {
                    StableLimit::Flow
                } else if qv > cs && qv > q {
                    StableLimit::Viscous
                } else {
                    StableLimit::Acoustic
                };
                *best = StableDt { dt, limit, element: el };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::{BoundariesSpec, BoundarySpec, FluidSpec, GridSpec, StateSpec};

    /// The fast path of `stable_dt` (no viscosity, equal h) gives the general loop's Δt to the
    /// bit, and its element and limit, on random states with compression, expansion and flows
    /// faster than sound.
    #[test]
    fn uniform_path_equals_the_general_loop() {
        let mut x = 7u64;
        let mut uniform = move |lo: f64, hi: f64| {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
        };
        for case in 0..20 {
            let grid = GridSpec { origin: [0.0; 3], lengths: [0.875, 0.75, 0.625], nx: 7, ny: 6, nz: 5 };
            let mut spec = FluidSpec::uniform(grid, StateSpec::new(1.0, 1.0, [0.0; 3]));
            spec.boundaries = BoundariesSpec::all(BoundarySpec::Wall);
            let mut f = Fluid::new(&spec).unwrap();
            let gas = f.gas();
            // Speeds from well below to well above the sound speeds (case-dependent scale).
            let (vs, ps) = (10f64.powf(uniform(-3.0, 1.0)), 10f64.powf(uniform(-2.0, 1.0)));
            for el in 0..f.grid().num_elements() {
                let rho = uniform(0.1, 2.0);
                f.set_element_state(el, rho, gas.energy(rho, ps * uniform(0.01, 1.0)));
            }
            let v: Vec<[f64; 3]> =
                (0..f.grid().num_nodes()).map(|_| [0, 1, 2].map(|_| vs * uniform(-1.0, 1.0))).collect();
            let g = f.grid().clone();
            f.set_velocities_with(|p| {
                let ijk = [0, 1, 2].map(|d| ((p[d] - g.origin[d]) / g.h[d]).round() as usize);
                v[g.node(ijk[0], ijk[1], ijk[2])]
            });
            // h = 0.125 exactly on every axis: `stable_dt` takes the uniform path.
            assert!(g.h == [0.125; 3]);
            let inv4h = [0.25 / g.h[0], 0.25 / g.h[1], 0.25 / g.h[2]];
            let cq2 = f.c_quad * f.c_quad;
            let fast = f.stable_dt();
            let general = f.stable_dt_general([true; 3], inv4h, cq2);
            assert_eq!(fast.dt.to_bits(), general.dt.to_bits(), "case {case}: {fast:?} against {general:?}");
            assert_eq!((fast.element, fast.limit), (general.element, general.limit), "case {case}");
        }
    }
}
