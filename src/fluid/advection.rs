//! Advection (remap) phase, Eq 12: the Lagrangian state is remapped back onto the fixed grid by
//! directional sweeps (x, y, z on even steps, z, y, x on odd steps), each a 1D finite-volume
//! update along grid lines, as in CloverLeaf.
//!
//! Contract:
//! - Volume fluxes: the volume swept through face a of a line during the step, Δt A v̄·e_d, from
//!   the Lagrangian phase (`vol_flux`, positive along +d). Because the Lagrangian volume is built
//!   from the same fluxes, the sweeps return the grid exactly to its fixed volumes.
//! - Sweep volumes of element E during the sweep along d: `pre` = V + Σ net outflow of the axes
//!   not yet swept (this one included), `post` = `pre` − net outflow along d (the first sweep
//!   starts from V_L, the last ends at V).
//! - Element quantities: mass flux through face a is Vf ρ_f, energy flux Mf e_f, with ρ_f, e_f
//!   the donor value (donor cell) or the donor value plus a limited slope times (1 − Courant)/2
//!   (Van Leer MUSCL, monotonised-central limiter); ρ with the volume Courant number
//!   |Vf| / pre_donor, e with the mass Courant number |Mf| / (ρ pre)_donor.
//! - Nodal momentum on the staggered grid: the dual cell of a node holds 1/8 of the mass of each
//!   element slot it touches. The mass flux through the dual face between nodes a−1 and a (which
//!   lies on the centre plane of element column a−1) is 1/8 Σ (Mf_{a−1} + Mf_a) summed over the up
//!   to four element lines around the node line; at a non-periodic end the outer dual face carries
//!   2/8 Σ Mf of the boundary face. With these fluxes the dual masses before and after the sweep
//!   are exactly the 1/8-sums of the element masses before and after, so each velocity component
//!   is updated as m_post v_new = m_pre v_old + Σ in − Σ out of (dual mass flux × face velocity),
//!   which conserves momentum exactly (to round-off).
//! - Ghosts: periodic lines wrap; other ends use the ghost state of `boundary` for elements and a
//!   copy of the end node for velocities (first order at those ends).
//! - Total energy (default, `energy_conserving`; spec/closures.md C30): each node's kinetic-energy
//!   deficit of each sweep, ½ m_pre v_old² + K_in − K_out − ½ m_post v_new² with the flux
//!   K = ½ × dual mass flux × face velocity², plus what the walls remove, is returned to internal
//!   energy after the sweeps: gains by mass, losses by internal energy, at most half of it per
//!   step (the rest carried), so e stays positive and Σ ρVe + Σ ½ m v² is conserved to round-off.

use super::boundary::ghost_state;
use super::config::{AdvectionScheme, BoundarySpec};
use super::grid::NodeRows;
use super::timestep::{face_speeds, largest_speeds, StableAcc};
use super::{Fluid, IdealGas, StableDt};

/// One node line of a momentum sweep (see `advect_momentum`): inputs `s` (transverse sums of
/// face mass fluxes, faces 0..=n), `t` (of post-sweep element masses), `vel` (velocities with two
/// ghosts each side, buffer a + 2 ↔ node a); outputs `vnew`, `mpost`, `dk`.
#[derive(Debug, Clone)]
pub struct LineScratch {
    s: Vec<f64>,
    t: Vec<f64>,
    nf: Vec<f64>,
    mpre: Vec<f64>,
    mpost: Vec<f64>,
    mpre_g: Vec<f64>,
    vel: [Vec<f64>; 3],
    sv: [Vec<f64>; 3],
    mom: [Vec<f64>; 3],
    kef: Vec<f64>,
    vnew: [Vec<f64>; 3],
    dk: Vec<f64>,
}

impl LineScratch {
    /// Buffers for lines of at most `n` elements.
    pub fn new(n: usize) -> Self {
        let z = |k: usize| vec![0.0; n + k];
        Self {
            s: z(1),
            t: z(1),
            nf: z(2),
            mpre: z(1),
            mpost: z(1),
            mpre_g: z(5),
            vel: [z(5), z(5), z(5)],
            sv: [z(5), z(5), z(5)],
            mom: [z(2), z(2), z(2)],
            kef: z(2),
            vnew: [z(1), z(1), z(1)],
            dk: z(1),
        }
    }

    /// Dual fluxes and masses, ghosts, face velocities and the updated line of `nl` nodes
    /// (`n` elements along the line).
    fn remap(&mut self, n: usize, nl: usize, periodic: bool, scheme: AdvectionScheme) {
        let ls = self;
        // Dual fluxes nf[a] (left of node a, a = 0..=nl) and dual masses. (Loops over `0..n + 1`
        // rather than `0..=n` in this file: an inclusive range's iterator keeps a flag of its
        // own, more instructions per pass of the hot loops, callgrind.)
        if periodic {
            ls.nf[0] = 0.125 * (ls.s[n - 1] + ls.s[0]);
            for a in 1..nl + 1 {
                ls.nf[a] = 0.125 * (ls.s[a - 1] + ls.s[a]);
            }
            ls.mpost[0] = 0.125 * (ls.t[n - 1] + ls.t[0]);
            for a in 1..nl {
                ls.mpost[a] = 0.125 * (ls.t[a - 1] + ls.t[a]);
            }
        } else {
            ls.nf[0] = 0.25 * ls.s[0];
            for a in 1..n + 1 {
                ls.nf[a] = 0.125 * (ls.s[a - 1] + ls.s[a]);
            }
            ls.nf[n + 1] = 0.25 * ls.s[n];
            ls.mpost[0] = 0.125 * ls.t[0];
            for a in 1..n {
                ls.mpost[a] = 0.125 * (ls.t[a - 1] + ls.t[a]);
            }
            ls.mpost[n] = 0.125 * ls.t[n - 1];
        }
        for a in 0..nl {
            ls.mpre[a] = ls.mpost[a] - ls.nf[a] + ls.nf[a + 1];
            ls.mpre_g[a + 2] = ls.mpre[a];
        }
        // Ghosts (wrapped or copies of the end nodes).
        for b in [0, 1, nl + 2, nl + 3] {
            let src =
                if periodic { ((b as isize - 2).rem_euclid(nl as isize)) as usize + 2 } else { b.clamp(2, nl + 1) };
            ls.mpre_g[b] = ls.mpre_g[src];
            for c in 0..3 {
                ls.vel[c][b] = ls.vel[c][src];
            }
        }
        match scheme {
            AdvectionScheme::Donor => {
                for a in 0..nl + 1 {
                    let flow = ls.nf[a];
                    let dn = if flow > 0.0 { a + 1 } else { a + 2 };
                    let mut ke = 0.0;
                    for c in 0..3 {
                        let vf = ls.vel[c][dn];
                        ls.mom[c][a] = flow * vf;
                        ke += vf * vf;
                    }
                    ls.kef[a] = 0.5 * flow * ke;
                }
            }
            AdvectionScheme::VanLeer => {
                for c in 0..3 {
                    let (vl, sl) = (&ls.vel[c], &mut ls.sv[c]);
                    for b in 1..nl + 3 {
                        sl[b] = mc_slope(vl[b] - vl[b - 1], vl[b + 1] - vl[b]);
                    }
                }
                // Slices of the line's exact lengths, so that the compiler can drop the index
                // checks of this loop and the next (fewer instructions, callgrind).
                let (vel, sv, mom) = (&ls.vel, &ls.sv, &mut ls.mom);
                let (vel, sv) = (
                    [&vel[0][..nl + 4], &vel[1][..nl + 4], &vel[2][..nl + 4]],
                    [&sv[0][..nl + 4], &sv[1][..nl + 4], &sv[2][..nl + 4]],
                );
                let [mx, my, mz] = mom;
                let mom = [&mut mx[..nl + 1], &mut my[..nl + 1], &mut mz[..nl + 1]];
                let (nf, mpre_g, kef) = (&ls.nf[..nl + 1], &ls.mpre_g[..nl + 4], &mut ls.kef[..nl + 1]);
                for a in 0..nl + 1 {
                    let flow = nf[a];
                    let (dn, sgn) = if flow > 0.0 { (a + 1, 0.5) } else { (a + 2, -0.5) };
                    let half = sgn * (1.0 - flow.abs() / mpre_g[dn]);
                    let mut ke = 0.0;
                    for c in 0..3 {
                        let vf = vel[c][dn] + half * sv[c][dn];
                        mom[c][a] = flow * vf;
                        ke += vf * vf;
                    }
                    kef[a] = 0.5 * flow * ke;
                }
            }
        }
        let (mpre_l, mpost_l, kef, dkl) = (&ls.mpre[..nl], &ls.mpost[..nl], &ls.kef[..nl + 1], &mut ls.dk[..nl]);
        let vel = [&ls.vel[0][..nl + 2], &ls.vel[1][..nl + 2], &ls.vel[2][..nl + 2]];
        let mom = [&ls.mom[0][..nl + 1], &ls.mom[1][..nl + 1], &ls.mom[2][..nl + 1]];
        let [nx, ny, nz] = &mut ls.vnew;
        let vnew = [&mut nx[..nl], &mut ny[..nl], &mut nz[..nl]];
        for a in 0..nl {
            let (mpre, mpost) = (mpre_l[a], mpost_l[a]);
            let inv = 1.0 / mpost;
            let mut dk = 0.0;
            for c in 0..3 {
                let v_old = vel[c][a + 2];
                let v_new = (v_old * mpre + mom[c][a] - mom[c][a + 1]) * inv;
                vnew[c][a] = v_new;
                dk += mpre * v_old * v_old - mpost * v_new * v_new;
            }
            dkl[a] = 0.5 * dk + kef[a] - kef[a + 1];
        }
    }
}

/// Lines swept together along y and z (see `advect_cells`). 16 rather than 8: 1–4 % less
/// advection time in each of five paired 7-step 96³ runs (load 2.6–2.9); 32 undecided in noise.
pub(crate) const BLOCK: usize = 16;

/// One element line of a mass/energy sweep, with two ghost cells on each side
/// (line index a ↔ buffer index a + 2 for `rho`, `e`, `pre`; faces and outputs unshifted).
#[derive(Debug, Clone)]
pub struct CellLine {
    rho: Vec<f64>,
    e: Vec<f64>,
    pre: Vec<f64>,
    post: Vec<f64>,
    vol: Vec<f64>,
    mf: Vec<f64>,
    ef: Vec<f64>,
    sr: Vec<f64>,
    se: Vec<f64>,
    rho_new: Vec<f64>,
    e_new: Vec<f64>,
    m_new: Vec<f64>,
}

impl CellLine {
    /// Buffers for lines of at most `n` elements.
    pub fn new(n: usize) -> Self {
        let z = |k: usize| vec![0.0; n + k];
        Self {
            rho: z(4),
            e: z(4),
            pre: z(4),
            post: z(0),
            vol: z(1),
            mf: z(1),
            ef: z(1),
            sr: z(4),
            se: z(4),
            rho_new: z(0),
            e_new: z(0),
            m_new: z(0),
        }
    }

    /// Ghosts, face fluxes and the updated line (`rho_new`, `e_new`, `m_new`) of `n` elements.
    fn remap(
        &mut self,
        n: usize,
        periodic: bool,
        bc: (&BoundarySpec, &BoundarySpec),
        gas: IdealGas,
        scheme: AdvectionScheme,
    ) {
        let l = self;
        if periodic {
            for gh in [0usize, 1, n + 2, n + 3] {
                let src = ((gh as isize - 2).rem_euclid(n as isize)) as usize + 2;
                l.rho[gh] = l.rho[src];
                l.e[gh] = l.e[src];
                l.pre[gh] = l.pre[src];
            }
        } else {
            let (rl, el) = ghost_state(bc.0, gas, l.rho[2], l.e[2]);
            let (rh, eh) = ghost_state(bc.1, gas, l.rho[n + 1], l.e[n + 1]);
            l.rho[0] = rl;
            l.rho[1] = rl;
            l.e[0] = el;
            l.e[1] = el;
            l.pre[0] = l.pre[2];
            l.pre[1] = l.pre[2];
            l.rho[n + 2] = rh;
            l.rho[n + 3] = rh;
            l.e[n + 2] = eh;
            l.e[n + 3] = eh;
            l.pre[n + 2] = l.pre[n + 1];
            l.pre[n + 3] = l.pre[n + 1];
        }
        // Fluxes through faces a = 0..=n (face a between buffer cells a + 1 and a + 2).
        match scheme {
            AdvectionScheme::Donor => {
                for a in 0..n + 1 {
                    let vf = l.vol[a];
                    let dn = if vf > 0.0 { a + 1 } else { a + 2 };
                    let mf = vf * l.rho[dn];
                    l.mf[a] = mf;
                    l.ef[a] = mf * l.e[dn];
                }
            }
            AdvectionScheme::VanLeer => {
                // Limited slopes of every cell that can be a donor (buffer 1..=n+2); the slope
                // seen along a leftward flow is the negative of this one.
                // Slices of the line's exact lengths (index checks dropped, as in the momentum).
                let (rho, e, pre) = (&l.rho[..n + 4], &l.e[..n + 4], &l.pre[..n + 4]);
                let (sr, se) = (&mut l.sr[..n + 4], &mut l.se[..n + 4]);
                for b in 1..n + 3 {
                    sr[b] = mc_slope(rho[b] - rho[b - 1], rho[b + 1] - rho[b]);
                    se[b] = mc_slope(e[b] - e[b - 1], e[b + 1] - e[b]);
                }
                let (vol, mfl, efl) = (&l.vol[..n + 1], &mut l.mf[..n + 1], &mut l.ef[..n + 1]);
                for a in 0..n + 1 {
                    let vf = vol[a];
                    let (dn, sgn) = if vf > 0.0 { (a + 1, 0.5) } else { (a + 2, -0.5) };
                    let (r, pre) = (rho[dn], pre[dn]);
                    let sigma = vf.abs() / pre;
                    let mf = vf * (r + sgn * (1.0 - sigma) * sr[dn]);
                    let sigma_m = mf.abs() / (r * pre);
                    mfl[a] = mf;
                    efl[a] = mf * (e[dn] + sgn * (1.0 - sigma_m) * se[dn]);
                }
            }
        }
        let (rho, e, pre, post) = (&l.rho[..n + 2], &l.e[..n + 2], &l.pre[..n + 2], &l.post[..n]);
        let (mf, ef) = (&l.mf[..n + 1], &l.ef[..n + 1]);
        let (rho_new, e_new, m_new) = (&mut l.rho_new[..n], &mut l.e_new[..n], &mut l.m_new[..n]);
        for a in 0..n {
            let m_pre = rho[a + 2] * pre[a + 2];
            let m_post = m_pre + mf[a] - mf[a + 1];
            e_new[a] = (e[a + 2] * m_pre + ef[a] - ef[a + 1]) / m_post;
            rho_new[a] = m_post / post[a];
            m_new[a] = m_post;
        }
    }
}

// Line gathers and scatters through strided iterators: no index check per element (the
// indexed loops' checks were a fifth of the sweeps' instructions, callgrind). Lines always lie
// inside the arrays; the assertions keep a short one from being truncated silently.
/// `dst[a] = src[start + a stride]` for every a of `dst`.
#[inline(always)]
fn gather(dst: &mut [f64], src: &[f64], start: usize, stride: usize) {
    debug_assert!(start + (dst.len() - 1) * stride < src.len());
    if stride == 1 {
        // (The x sweep's lines: a plain copy, without the strided iterator's bookkeeping.)
        dst.copy_from_slice(&src[start..start + dst.len()]);
        return;
    }
    for (d, &s) in dst.iter_mut().zip(src[start..].iter().step_by(stride)) {
        *d = s;
    }
}

/// `dst[start + a stride] = src[a]` for every a of `src`.
#[inline(always)]
fn scatter(dst: &mut [f64], start: usize, stride: usize, src: &[f64]) {
    debug_assert!(start + (src.len() - 1) * stride < dst.len());
    if stride == 1 {
        dst[start..start + src.len()].copy_from_slice(src);
        return;
    }
    for (d, &s) in dst[start..].iter_mut().step_by(stride).zip(src) {
        *d = s;
    }
}

/// Monotonised-central limited slope (Van Leer 1977): 0 at extrema, else
/// sign · min(2|Δ⁻|, 2|Δ⁺|, |Δ⁻ + Δ⁺|/2).
#[inline]
pub fn mc_slope(du: f64, dd: f64) -> f64 {
    // Plain comparisons (no NaN handling of f64::min) and a select rather than an early return:
    // this is the innermost operation of the Van Leer sweeps.
    let min = |a: f64, b: f64| if a < b { a } else { b };
    let m = min(min(2.0 * du.abs(), 2.0 * dd.abs()), 0.5 * (du + dd).abs());
    if du * dd > 0.0 {
        m.copysign(du)
    } else {
        0.0
    }
}

impl Fluid {
    /// Step 4, Eq 12 (∂φ/∂t + c·∇φ = 0 with c = v, the grid fixed): the whole remap of mass,
    /// internal energy and momentum by directional sweeps in alternating order, donor cell or Van
    /// Leer (`mc_slope`), then wall conditions, the kinetic-energy return of the remap (C30, the
    /// default), ambient elements and the EOS p = (γ − 1) ρ e; the last three element by element
    /// in one pass, which also computes the stable step of the state it leaves ([`Fluid::stable_dt`]).
    pub fn advect(&mut self) {
        let t0 = std::time::Instant::now();
        self.stable = None;
        let order = if self.steps % 2 == 0 { [0, 1, 2] } else { [2, 1, 0] };
        // (`dke` starts each step with the remainder the cap of C30 held back, usually 0.)
        for s in 0..3 {
            let d = order[s];
            if self.grid.is_trivial_axis(d, &self.bc) {
                continue;
            }
            self.advect_cells(&order[s..]);
            self.advect_momentum(d);
        }
        self.apply_velocity_bcs(self.energy_conserving);
        if self.energy_conserving {
            self.kinetic_energy_shares();
        }
        let acc = StableAcc::new(self);
        let (ok, stable) = if acc.uniform { self.finish_state::<true>(acc) } else { self.finish_state::<false>(acc) };
        (self.step_ok, self.stable) = (ok, Some(stable));
        super::timing::add_since(&mut self.timing.advection, t0);
    }

    /// The last pass of the advection, element by element in element order, with the nodal v
    /// (final: the walls have acted) sliding along each x row: the element half of the
    /// kinetic-energy return (C30, when energy-conserving; the shares of
    /// [`Fluid::kinetic_energy_shares`] in the force buffer), the ambient reset, the EOS
    /// p = (γ − 1) ρ e with the check of `check_step` (finite ρ > 0, p > 0 and finite e, returned),
    /// and the stable step of the state so left, through `acc` (returned). One pass instead of
    /// four (return, ambient, EOS, and `stable_dt`'s own, which re-read ρ, p and v): the same
    /// operations on the same values in the same order, so the same state and Δt to the bit.
    #[inline(never)]
    fn finish_state<const UNIFORM: bool>(&mut self, mut acc: StableAcc) -> (bool, StableDt) {
        let g = &self.grid;
        let [nx, ny, nz] = g.n;
        let px = &g.plane[0];
        let gas = self.gas;
        let ec = self.energy_conserving;
        let (rho, e, p, v, share) = (&mut self.rho, &mut self.e, &mut self.p, &self.v, &self.force);
        // The ambient elements in element order (sorted, distinct): the next one to reset.
        let (ambient, mut next) = (&self.ambient, 0);
        let mut ok = true;
        for k in 0..nz {
            for j in 0..ny {
                let rows = g.node_rows(j, k);
                let mut lo = rows.face3(px[0], v);
                let mut lo_max = face_speeds(&lo);
                for i in 0..nx {
                    let el = i + nx * (j + ny * k);
                    if ec {
                        // (Loaded node by node: sliding the shares along the row as v is, 4
                        // loads per element instead of 8, measured 3 M instructions more over
                        // the 32³ bench box, callgrind.)
                        let (mut gain, mut frac) = (0.0, 0.0);
                        for n in rows.nodes(px[i], px[i + 1]) {
                            gain += share[n][0];
                            frac += share[n][1];
                        }
                        e[el] = e[el] * (1.0 + 0.125 * frac) + 0.125 * gain;
                    }
                    if next < ambient.len() && ambient[next].0 == el {
                        (rho[el], e[el]) = (ambient[next].1, ambient[next].2);
                        next += 1;
                    }
                    let (r, en) = (rho[el], e[el]);
                    let pe = gas.pressure(r, en);
                    p[el] = pe;
                    // `check_step`'s element half: finite ρ > 0, p > 0 and finite e, here as
                    // 0 < x < ∞ (false for NaN). A finite e is implied: with ρ > 0, p =
                    // ((γ − 1) ρ) e is ±∞ or NaN when e is ±∞ or NaN. `&`, not `&&`: no branch
                    // per element.
                    ok &= (r > 0.0) & (r < f64::INFINITY) & (pe > 0.0) & (pe < f64::INFINITY);
                    let hi = rows.face3(px[i + 1], v);
                    let hi_max = face_speeds(&hi);
                    let vl = NodeRows::hex3(&lo, &hi);
                    let vmax = largest_speeds(&lo_max, &hi_max);
                    (lo, lo_max) = (hi, hi_max);
                    acc.element::<UNIFORM>(el, r, pe, &vl, &vmax);
                }
            }
        }
        (ok, acc.result::<UNIFORM>())
    }

    /// Mass and energy sweep along `remaining[0]`, `remaining` being the axes not yet swept;
    /// stores the face mass fluxes in `mass_flux`. The sweep volumes are formed in the gather
    /// from the face volume fluxes (not stored: 16 B per element, and a pass, less): `pre` = V
    /// plus the net outflow of every remaining axis, summed in the order x, y, z; `post` = `pre`
    /// less that of this axis.
    // Kernels stay out of line so that profiles show each one's share of a step.
    #[inline(never)]
    fn advect_cells(&mut self, remaining: &[usize]) {
        let g = &self.grid;
        let d = remaining[0];
        let n = g.n[d];
        let vol = g.volume();
        let has = [0, 1, 2].map(|a| remaining.contains(&a));
        // Strides of the face arrays of each axis `a`: along `d` (the line) and along `a` (from
        // an element's low face to its high face). Along x they are all 1 (the block's offset b).
        let fstride = |a: usize, along: usize| {
            let mut m = g.n;
            m[a] += 1;
            [1, m[0], m[0] * m[1]][along]
        };
        let line_stride = [0, 1, 2].map(|a| fstride(a, d));
        let high = [0, 1, 2].map(|a| fstride(a, a));
        let (d1, d2) = if d == 0 {
            (1, 2)
        } else if d == 1 {
            (0, 2)
        } else {
            (0, 1)
        };
        let sd = g.elem_stride(d);
        let periodic = g.periodic[d];
        let scheme = self.scheme;
        let gas = self.gas;
        let bc = (&self.bc[2 * d], &self.bc[2 * d + 1]);
        // Sweeps along y and z take BLOCK neighbouring lines (consecutive i, which share cache
        // lines) at a time: one line alone touches a new cache line per element, all mapping to
        // the same cache set when the stride is a multiple of 4 kB (e.g. z on a 96³ grid).
        let block = if d == 0 { 1 } else { BLOCK };
        for t2 in 0..g.n[d2] {
            let mut t1 = 0;
            while t1 < g.n[d1] {
                let nb = block.min(g.n[d1] - t1);
                let mut ijk = [0; 3];
                ijk[d1] = t1;
                ijk[d2] = t2;
                let e0 = g.elem(ijk[0], ijk[1], ijk[2]);
                let f0 = g.face(d, ijk[0], ijk[1], ijk[2]);
                let lo0 = [0, 1, 2].map(|a| g.face(a, ijk[0], ijk[1], ijk[2]));
                let lines = &mut self.cell_lines[..nb];
                let flux = &self.vol_flux;
                // Gather with two ghosts on each side (line index a ↔ buffer a + 2); the lines
                // of a block are at e0 + b (d1 is x whenever the block is wider than 1). Element
                // by element across the block, not line by line: the block's values at one a
                // share a cache line, and a line-by-line gather of a z sweep at 96³ (stride a
                // multiple of 4 kB, every element in the same L1 set) fetched each cache line
                // once per line of the block (spec/performance.md).
                if nb == 1 {
                    let l = &mut lines[0];
                    gather(&mut l.rho[2..n + 2], &self.rho, e0, sd);
                    gather(&mut l.e[2..n + 2], &self.e, e0, sd);
                    gather(&mut l.vol[..n + 1], &flux[d], f0, sd);
                } else {
                    for a in 0..n {
                        let at = e0 + a * sd;
                        let (rho, e) = (&self.rho[at..at + nb], &self.e[at..at + nb]);
                        for ((l, &r), &e) in lines.iter_mut().zip(rho).zip(e) {
                            l.rho[a + 2] = r;
                            l.e[a + 2] = e;
                        }
                    }
                    for a in 0..n + 1 {
                        let at = f0 + a * sd;
                        for (l, &v) in lines.iter_mut().zip(&flux[d][at..at + nb]) {
                            l.vol[a] = v;
                        }
                    }
                }
                // pre = V + the net outflow of each remaining axis, added x, y, z in turn; post =
                // pre − that of this axis (kept in `post` meanwhile). Per axis, the faces of the
                // x line's elements, or of the block's lines at one a, are contiguous: slices,
                // no index check per value (callgrind, spec/performance.md).
                if nb == 1 && line_stride == [1, 1, 1] {
                    let l = &mut lines[0];
                    l.pre[2..n + 2].fill(vol);
                    for ax in 0..3 {
                        if has[ax] {
                            let (lo, hi) = (lo0[ax], lo0[ax] + high[ax]);
                            let (fl, fh) = (&flux[ax][lo..lo + n], &flux[ax][hi..hi + n]);
                            let (pre, post) = (&mut l.pre[2..n + 2], &mut l.post[..n]);
                            for (((p, q), &x0), &x1) in pre.iter_mut().zip(post.iter_mut()).zip(fl).zip(fh) {
                                let net = x1 - x0;
                                *p += net;
                                if ax == d {
                                    *q = net;
                                }
                            }
                        }
                    }
                    for (q, &p) in l.post[..n].iter_mut().zip(&l.pre[2..n + 2]) {
                        *q = p - *q;
                    }
                } else {
                    for a in 0..n {
                        for l in lines.iter_mut() {
                            l.pre[a + 2] = vol;
                        }
                        for ax in 0..3 {
                            if has[ax] {
                                let lo = lo0[ax] + a * line_stride[ax];
                                let hi = lo + high[ax];
                                let (fl, fh) = (&flux[ax][lo..lo + nb], &flux[ax][hi..hi + nb]);
                                for ((l, &x0), &x1) in lines.iter_mut().zip(fl).zip(fh) {
                                    let net = x1 - x0;
                                    l.pre[a + 2] += net;
                                    if ax == d {
                                        l.post[a] = net;
                                    }
                                }
                            }
                        }
                        for l in lines.iter_mut() {
                            l.post[a] = l.pre[a + 2] - l.post[a];
                        }
                    }
                }
                for l in lines.iter_mut() {
                    l.remap(n, periodic, bc, gas, scheme);
                }
                if nb == 1 {
                    let l = &lines[0];
                    scatter(&mut self.rho, e0, sd, &l.rho_new[..n]);
                    scatter(&mut self.e, e0, sd, &l.e_new[..n]);
                    scatter(&mut self.post_mass, e0, sd, &l.m_new[..n]);
                    scatter(&mut self.mass_flux, f0, sd, &l.mf[..n + 1]);
                } else {
                    for a in 0..n {
                        let at = e0 + a * sd;
                        let (rho, e) = (&mut self.rho[at..at + nb], &mut self.e[at..at + nb]);
                        let m = &mut self.post_mass[at..at + nb];
                        for (((l, r), e), m) in lines.iter().zip(rho).zip(e).zip(m) {
                            (*r, *e, *m) = (l.rho_new[a], l.e_new[a], l.m_new[a]);
                        }
                    }
                    for a in 0..n + 1 {
                        let at = f0 + a * sd;
                        for (l, f) in lines.iter().zip(&mut self.mass_flux[at..at + nb]) {
                            *f = l.mf[a];
                        }
                    }
                }
                t1 += nb;
            }
        }
    }

    /// Nodal momentum sweep along `d` (after `advect_cells(d)`); also leaves the post-sweep
    /// nodal masses in `mass` and, when energy-conserving, the kinetic energy lost in `dke`.
    #[inline(never)]
    fn advect_momentum(&mut self, d: usize) {
        let g = &self.grid;
        let n = g.n[d];
        let nl = g.nn[d];
        let (d1, d2) = if d == 0 {
            (1, 2)
        } else if d == 1 {
            (0, 2)
        } else {
            (0, 1)
        };
        let sd = g.elem_stride(d);
        let sn = g.node_stride(d);
        let periodic = g.periodic[d];
        let scheme = self.scheme;
        let track = self.energy_conserving;
        // As in `advect_cells`: along y and z, BLOCK neighbouring node lines (consecutive I) at once.
        let block = if d == 0 { 1 } else { BLOCK };
        for t2 in 0..g.nn[d2] {
            let adj2 = g.adjacent_along(d2, t2);
            let mut t1 = 0;
            while t1 < g.nn[d1] {
                let nb = block.min(g.nn[d1] - t1);
                let lines = &mut self.mom_lines[..nb];
                // The up to four element lines around each node line: face and element bases
                // along d, with weight 1 (exists) or 0 (outside a non-periodic box).
                let mut bases = [[(0usize, 0usize, 0.0f64); 4]; BLOCK];
                for (b, base) in bases.iter_mut().enumerate().take(nb) {
                    let adj1 = g.adjacent_along(d1, t1 + b);
                    let mut k = 0;
                    for &(e1, w1) in &adj1 {
                        for &(e2, w2) in &adj2 {
                            let mut ijk = [0; 3];
                            ijk[d1] = e1;
                            ijk[d2] = e2;
                            base[k] = (g.face(d, ijk[0], ijk[1], ijk[2]), g.elem(ijk[0], ijk[1], ijk[2]), w1 * w2);
                            k += 1;
                        }
                    }
                }
                // Transverse sums of face mass fluxes (s) and post-sweep element masses (t).
                if nb == 1 && sd == 1 {
                    // One line along x: its four element lines are contiguous, so each sum is
                    // formed from four slices (no index check per value), in the same order.
                    let [(f0, e0, w0), (f1, e1, w1), (f2, e2, w2), (f3, e3, w3)] = bases[0];
                    let l = &mut lines[0];
                    let mf = &self.mass_flux;
                    let (m0, m1, m2, m3) =
                        (&mf[f0..f0 + n + 1], &mf[f1..f1 + n + 1], &mf[f2..f2 + n + 1], &mf[f3..f3 + n + 1]);
                    for ((((s, &x0), &x1), &x2), &x3) in l.s[..n + 1].iter_mut().zip(m0).zip(m1).zip(m2).zip(m3) {
                        *s = 0.0 + w0 * x0 + w1 * x1 + w2 * x2 + w3 * x3;
                    }
                    let pm = &self.post_mass;
                    let (p0, p1, p2, p3) = (&pm[e0..e0 + n], &pm[e1..e1 + n], &pm[e2..e2 + n], &pm[e3..e3 + n]);
                    for ((((t, &x0), &x1), &x2), &x3) in l.t[..n].iter_mut().zip(p0).zip(p1).zip(p2).zip(p3) {
                        *t = 0.0 + w0 * x0 + w1 * x1 + w2 * x2 + w3 * x3;
                    }
                } else {
                    for a in 0..n + 1 {
                        for (l, base) in lines.iter_mut().zip(&bases) {
                            let mut sum = 0.0;
                            for &(f, _, w) in base {
                                sum += w * self.mass_flux[f + a * sd];
                            }
                            l.s[a] = sum;
                        }
                    }
                    for a in 0..n {
                        for (l, base) in lines.iter_mut().zip(&bases) {
                            let mut sum = 0.0;
                            for &(_, e, w) in base {
                                sum += w * self.post_mass[e + a * sd];
                            }
                            l.t[a] = sum;
                        }
                    }
                }
                let mut ijk = [0; 3];
                ijk[d1] = t1;
                ijk[d2] = t2;
                let n0 = g.node(ijk[0], ijk[1], ijk[2]);
                // Gather velocities (buffer index a + 2 ↔ node a); node lines of a block are at
                // n0 + b (d1 is x whenever the block is wider than 1).
                // The block's nb values at node a are one slice of each array, zipped with the
                // lines: one index check per slice instead of one per value (the strided
                // gathers and scatters of `advect_cells` measured no gain here, callgrind).
                if nb == 1 && sn == 1 {
                    // A line along x: its nodes are contiguous, each component one copy.
                    for c in 0..3 {
                        lines[0].vel[c][2..nl + 2].copy_from_slice(&self.v[c][n0..n0 + nl]);
                    }
                } else {
                    for a in 0..nl {
                        let node = n0 + a * sn;
                        let [vx, vy, vz] = &self.v;
                        let (vx, vy, vz) = (&vx[node..node + nb], &vy[node..node + nb], &vz[node..node + nb]);
                        for (((l, &x), &y), &z) in lines.iter_mut().zip(vx).zip(vy).zip(vz) {
                            (l.vel[0][a + 2], l.vel[1][a + 2], l.vel[2][a + 2]) = (x, y, z);
                        }
                    }
                }
                for l in lines.iter_mut() {
                    l.remap(n, nl, periodic, scheme);
                }
                if nb == 1 && sn == 1 {
                    let l = &lines[0];
                    for c in 0..3 {
                        self.v[c][n0..n0 + nl].copy_from_slice(&l.vnew[c][..nl]);
                    }
                    self.mass[n0..n0 + nl].copy_from_slice(&l.mpost[..nl]);
                    if track {
                        for (k, &x) in self.dke[n0..n0 + nl].iter_mut().zip(&l.dk[..nl]) {
                            *k += x;
                        }
                    }
                } else {
                    for a in 0..nl {
                        let node = n0 + a * sn;
                        let [vx, vy, vz] = &mut self.v;
                        let (vx, vy, vz) =
                            (&mut vx[node..node + nb], &mut vy[node..node + nb], &mut vz[node..node + nb]);
                        let mass = &mut self.mass[node..node + nb];
                        for ((((l, x), y), z), m) in lines.iter().zip(vx).zip(vy).zip(vz).zip(mass) {
                            (*x, *y, *z, *m) = (l.vnew[0][a], l.vnew[1][a], l.vnew[2][a], l.mpost[a]);
                        }
                        if track {
                            for (l, k) in lines.iter().zip(&mut self.dke[node..node + nb]) {
                                *k += l.dk[a];
                            }
                        }
                    }
                }
                t1 += nb;
            }
        }
    }

    /// Gives the kinetic energy lost by the momentum remap (`dke`, per node, plus any remainder
    /// carried from the previous step) back to the elements as internal energy (spec/closures.md
    /// C30). A node's gain (dke_a ≥ 0) goes to its element slots by mass, Δe_E = dke_a / (8 m_a);
    /// a node's loss (dke_a < 0: the remap made kinetic energy there) is taken from its slots in
    /// proportion to their internal energy, each losing the fraction r_a = dke_a / U_a of it
    /// (U_a = Σ_slots ρ_E V e_E / 8), capped at `KE_LOSS_CAP`; what the cap holds back stays in
    /// `dke` for the next step. Hence e_E^new ≥ (1 − KE_LOSS_CAP) e_E > 0, and Σ ρVe + Σ ½mv²
    /// + Σ dke is unchanged to round-off.
    ///
    /// This forms each node's shares (gain per unit mass, fraction) in the force buffer; the
    /// elements take theirs, e_E ← e_E (1 + Σ_a fraction_a / 8) + Σ_a gain_a / 8 over their 8
    /// nodes, in the advection's last pass (`finish_state`).
    fn kinetic_energy_shares(&mut self) {
        let g = &self.grid;
        let v8 = 0.125 * g.volume();
        let [nx, ny, nz] = g.n;
        let px = &g.plane[0];
        // share[a] = [gain per unit mass, fraction of internal energy]; first U_a in [1]. The
        // force buffer is free after the velocity update and serves as this scratch.
        let share = &mut self.force;
        share.fill([0.0; 4]);
        for k in 0..nz {
            for j in 0..ny {
                let rows = g.node_rows(j, k);
                for i in 0..nx {
                    let el = i + nx * (j + ny * k);
                    let u = v8 * self.rho[el] * self.e[el];
                    for n in rows.nodes(px[i], px[i + 1]) {
                        share[n][1] += u;
                    }
                }
            }
        }
        for ((s, d), &m) in share.iter_mut().zip(self.dke.iter_mut()).zip(&self.mass) {
            if *d >= 0.0 {
                (s[0], s[1]) = (*d / m, 0.0);
                *d = 0.0;
            } else {
                let u = s[1];
                let take = if u > 0.0 { d.max(-KE_LOSS_CAP * u) } else { 0.0 };
                (s[0], s[1]) = (0.0, if u > 0.0 { take / u } else { 0.0 });
                *d -= take;
            }
        }
    }
}

/// Largest fraction of the internal energy of a node's element slots that one step's kinetic-energy
/// return may take away (C30): keeps e ≥ (1 − cap) e > 0 in every element.
pub const KE_LOSS_CAP: f64 = 0.5;
