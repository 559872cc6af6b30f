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
use super::{Fluid, IdealGas};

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
    /// The stable time step of the current state. After a step it is the value the advection's
    /// last pass computed from the state it had just written (`Fluid::advect`: one pass over the
    /// elements fewer per step); once anything has changed the state since (a setter, an
    /// impulse, a phase of the next step) it is computed here, by the same per-element code in
    /// the same element order, so the two give the same Δt, element and limit to the bit.
    pub fn stable_dt(&self) -> StableDt {
        match self.stable {
            Some(s) => s,
            None => self.stable_dt_now(),
        }
    }

    /// [`Fluid::stable_dt`] computed from the state, in a pass of its own, whether or not a
    /// value is kept (the benchmark of the stable step's kernel; the tests of the kept value).
    pub fn stable_dt_now(&self) -> StableDt {
        let acc = StableAcc::new(self);
        if acc.uniform {
            self.stable_dt_pass::<true>(acc)
        } else {
            self.stable_dt_pass::<false>(acc)
        }
    }

    /// Every element into `acc` in element order, the nodal v sliding along each x row (as in
    /// `lagrange_forces`); `UNIFORM` as [`StableAcc::element`].
    fn stable_dt_pass<const UNIFORM: bool>(&self, mut acc: StableAcc) -> StableDt {
        let g = &self.grid;
        let [nx, ny, nz] = g.n;
        let px = &g.plane[0];
        for k in 0..nz {
            for j in 0..ny {
                let rows = g.node_rows(j, k);
                let mut lo = rows.face3(px[0], &self.v);
                let mut lo_max = face_speeds(&lo);
                for i in 0..nx {
                    let el = i + nx * (j + ny * k);
                    let hi = rows.face3(px[i + 1], &self.v);
                    let hi_max = face_speeds(&hi);
                    let vl = NodeRows::hex3(&lo, &hi);
                    let vmax = largest_speeds(&lo_max, &hi_max);
                    (lo, lo_max) = (hi, hi_max);
                    acc.element::<UNIFORM>(el, self.rho[el], self.p[el], &vl, &vmax);
                }
            }
        }
        acc.result::<UNIFORM>()
    }
}

/// max_a |v_d,a| over the 4 nodes of an x face, per component d (0 if all are NaN). A plain
/// comparison rather than f64::max (whose NaN handling cost a third of the stable step,
/// callgrind): NaN never wins. Formed once per face and shared by the two elements of the face
/// ([`largest_speeds`]): the largest of a set of values is the same whatever the grouping (all
/// are ≥ +0 here, and NaN is passed over in every group), so the element's max_a |v_d,a| is the
/// same to the bit as over its 8 nodes at once, for half the comparisons.
#[inline(always)]
pub(crate) fn face_speeds(face: &[[f64; 4]; 3]) -> [f64; 3] {
    let mut m = [0.0f64; 3];
    for d in 0..3 {
        for x in face[d] {
            if x.abs() > m[d] {
                m[d] = x.abs();
            }
        }
    }
    m
}

/// max_a |v_d,a| of an element from those of its low and high x faces ([`face_speeds`]).
#[inline(always)]
pub(crate) fn largest_speeds(lo: &[f64; 3], hi: &[f64; 3]) -> [f64; 3] {
    let pick = |a: f64, b: f64| if b > a { b } else { a };
    [pick(lo[0], hi[0]), pick(lo[1], hi[1]), pick(lo[2], hi[2])]
}

/// The stable step being accumulated over the elements in element order: its parameters and the
/// running result. One per pass, shared by [`Fluid::stable_dt`]'s own pass and the advection's
/// last pass, which feeds it the state as it writes it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StableAcc {
    gas: IdealGas,
    c_lin: f64,
    cq2: f64,
    mu: f64,
    h: [f64; 3],
    inv4h: [f64; 3],
    active: [bool; 3],
    /// No viscosity and one h on every active axis: the uniform form of [`StableAcc::element`].
    pub(crate) uniform: bool,
    /// That h (uniform form).
    hu: f64,
    /// Uniform form: the largest c_eff + |v_d| so far, its element, whether the flow term
    /// dominated there.
    den: f64,
    element: usize,
    flow: bool,
    /// General form: the smallest Δt so far.
    best: StableDt,
}

impl StableAcc {
    /// An empty accumulator for the stable step of `f` (its grid, gas, viscosities, boundaries).
    pub(crate) fn new(f: &Fluid) -> Self {
        let g = &f.grid;
        let active = [0, 1, 2].map(|d| !g.is_trivial_axis(d, &f.bc));
        // Without viscosity Q_d is one Q for every axis, and on a grid of equal active h_d the
        // element's limit is h / (c_eff + max_d max_a |v_d|) and the grid's h / max_e(that
        // denominator): one square root and no division per element instead of three each (the
        // same Δt to the bit: rounding is monotone, so the largest denominator gives the
        // smallest quotient; the element named is the first with the largest denominator, which
        // differs from the first with the smallest Δt only when two denominators round to one Δt).
        let hs: Vec<f64> = (0..3).filter(|&d| active[d]).map(|d| g.h[d]).collect();
        let uniform = f.mu == 0.0 && !hs.is_empty() && hs.iter().all(|&h| h == hs[0]);
        StableAcc {
            gas: f.gas,
            c_lin: f.c_lin,
            cq2: f.c_quad * f.c_quad,
            mu: f.mu,
            h: g.h,
            inv4h: [0.25 / g.h[0], 0.25 / g.h[1], 0.25 / g.h[2]],
            active,
            uniform,
            hu: if uniform { hs[0] } else { 0.0 },
            den: 0.0,
            element: 0,
            flow: false,
            best: StableDt { dt: f64::INFINITY, limit: StableLimit::Acoustic, element: 0 },
        }
    }

    /// The stable step of the state accumulated so far, by the form `UNIFORM` of
    /// [`StableAcc::element`].
    pub(crate) fn result<const UNIFORM: bool>(&self) -> StableDt {
        if UNIFORM {
            let limit = if self.flow { StableLimit::Flow } else { StableLimit::Acoustic };
            StableDt { dt: self.hu / self.den, limit, element: self.element }
        } else {
            self.best
        }
    }

    /// Element `el` with density `rho`, pressure `p`, nodal velocities `vl` (local order) and
    /// their largest magnitudes per component `vmax` ([`largest_speeds`]), in the uniform form
    /// (`UNIFORM`, valid only when `self.uniform`) or the general one (element by element and
    /// axis by axis, any viscosity and grid).
    #[inline(always)]
    pub(crate) fn element<const UNIFORM: bool>(
        &mut self,
        el: usize,
        rho: f64,
        p: f64,
        vl: &[[f64; 8]; 3],
        vmax_d: &[f64; 3],
    ) {
        // (Only the diagonal is used; the compiler drops the rest. One square root per
        // element and one division at the end instead of three each measured 15 % slower,
        // in instructions and in paired runs, and was reverted; the uniform form below has no
        // division per element.)
        let l = velocity_gradient(vl, self.inv4h);
        let div = l[0][0] + l[1][1] + l[2][2];
        let cs = self.gas.sound_speed(rho, p);
        // Continuous in div v (C80): linear term everywhere, quadratic in compression.
        let q = if div < 0.0 {
            self.c_lin * cs - Q_QUAD_WEIGHT * self.cq2 * viscosity_length(&l, self.h) * div
        } else {
            self.c_lin * cs
        };
        let active = self.active;
        if UNIFORM {
            // Q_d = q + 2ν/h_d with ν = μ/ρ = 0: q + 0 as the general form adds it, and NaN
            // where ρ = 0 as there (0/0: the element is passed over).
            let qd = if rho == 0.0 { f64::NAN } else { q + 0.0 };
            let c_eff = qd + (qd * qd + cs * cs).sqrt();
            let mut vmax = 0.0f64;
            for d in 0..3 {
                if active[d] && vmax_d[d] > vmax {
                    vmax = vmax_d[d];
                }
            }
            let s = c_eff + vmax;
            if s > self.den {
                (self.den, self.element, self.flow) = (s, el, vmax > c_eff);
            }
            return;
        }
        let nu = self.mu / rho;
        for d in 0..3 {
            if !active[d] {
                continue;
            }
            let qv = 2.0 * nu / self.h[d];
            let qd = q + qv;
            let c_eff = qd + (qd * qd + cs * cs).sqrt();
            let vmax = vmax_d[d];
            let dt = self.h[d] / (c_eff + vmax);
            if dt < self.best.dt {
                let limit = if vmax > c_eff {
                    StableLimit::Flow
                } else if qv > cs && qv > q {
                    StableLimit::Viscous
                } else {
                    StableLimit::Acoustic
                };
                self.best = StableDt { dt, limit, element: el };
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
            let acc = StableAcc::new(&f);
            assert!(acc.uniform);
            let fast = f.stable_dt();
            let general = f.stable_dt_pass::<false>(acc);
            assert_eq!(fast.dt.to_bits(), general.dt.to_bits(), "case {case}: {fast:?} against {general:?}");
            assert_eq!((fast.element, fast.limit), (general.element, general.limit), "case {case}");
        }
    }

    /// The stable step the advection's last pass leaves for `stable_dt` is, after every step, the
    /// one its own pass computes from the state, to the bit (Δt, element, limit): on the uniform
    /// path and the general one (unequal h, viscosity), with and without the kinetic-energy
    /// return, with ambient elements, periodic and wall faces; and a setter or an impulse after
    /// the step drops it (so that `stable_dt` sees the changed state).
    #[test]
    fn cached_step_equals_its_own_pass() {
        let mut x = 11u64;
        let mut uniform = move |lo: f64, hi: f64| {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
        };
        // (lengths, ny, viscosity, energy-conserving, ambient, periodic x, ramped inflow at z_min,
        // uniform path expected); ny = 1 between walls is a trivial axis (the shock tubes' layout)
        let cases = [
            ([1.0, 0.875, 0.75], 7, 0.0, true, false, false, false, true),
            ([1.0, 0.875, 0.75], 7, 0.0, false, true, true, false, true),
            ([1.0, 1.0, 0.75], 7, 0.0, true, true, false, false, false),
            ([1.0, 0.875, 0.75], 7, 1e-3, true, false, true, false, false),
            ([1.0, 0.125, 0.75], 1, 0.0, true, false, false, true, true),
            ([1.0, 0.125, 0.75], 1, 1e-3, true, false, false, true, false),
        ];
        for (case, &(lengths, ny, mu, ec, ambient, periodic, inflow, fast)) in cases.iter().enumerate() {
            let grid = GridSpec { origin: [0.0; 3], lengths, nx: 8, ny, nz: 6 };
            let mut spec = FluidSpec::uniform(grid, StateSpec::new(1.0, 1.0, [0.0; 3]));
            spec.boundaries = BoundariesSpec::all(BoundarySpec::Wall);
            if periodic {
                (spec.boundaries.x_min, spec.boundaries.x_max) = (BoundarySpec::Periodic, BoundarySpec::Periodic);
            }
            if inflow {
                spec.boundaries.z_min = BoundarySpec::Inflow(crate::fluid::InflowSpec {
                    velocity: [0.0, 0.0, 0.3],
                    rho: None,
                    p: None,
                    ramp_time: Some(1e-2),
                });
                spec.boundaries.z_max = BoundarySpec::Outflow(crate::fluid::OutflowSpec { pressure: 0.4 });
            }
            spec.gas.viscosity = mu;
            spec.energy_conserving = ec;
            if ambient {
                let (min, max) = ([0.0; 3], [0.3, 0.3, 0.3]);
                spec.ambient.push(crate::fluid::RegionSpec {
                    min,
                    max,
                    rho: 0.5,
                    p: Some(0.4),
                    e: None,
                    velocity: [0.0; 3],
                });
            }
            let mut f = Fluid::new(&spec).unwrap();
            let gas = f.gas();
            for el in 0..f.grid().num_elements() {
                let rho = uniform(0.2, 2.0);
                f.set_element_state(el, rho, gas.energy(rho, uniform(0.1, 2.0)));
            }
            f.set_velocities_with(|p| [0.3 * (7.0 * p[1]).sin(), -0.2 * (5.0 * p[2]).cos(), 0.4 * (3.0 * p[0]).sin()]);
            assert!(f.stable.is_none(), "case {case}: a setter leaves no cached step");
            assert_eq!(StableAcc::new(&f).uniform, fast, "case {case}");
            for step in 0..6 {
                let dt = 0.5 * f.stable_dt().dt;
                f.step(dt);
                let (cached, own) = (f.stable.expect("the step leaves its stable step"), f.stable_dt_now());
                assert_eq!(
                    cached.dt.to_bits(),
                    own.dt.to_bits(),
                    "case {case}, step {step}: {cached:?} against {own:?}"
                );
                assert_eq!((cached.element, cached.limit), (own.element, own.limit), "case {case}, step {step}");
                assert_eq!(f.stable_dt(), cached);
            }
            f.add_nodal_impulse(0, [1e-3, 0.0, 0.0]);
            assert!(f.stable.is_none(), "case {case}: an impulse drops the cached step");
            f.step(0.5 * f.stable_dt().dt);
            f.set_element_state(3, 1.0, 1.0);
            assert!(f.stable.is_none(), "case {case}: a setter drops the cached step");
        }
    }
}
