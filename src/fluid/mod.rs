//! Eulerian fluid (Eq 1–12): compressible Navier–Stokes on a fixed Cartesian grid of 8-node
//! hexahedra, solved by operator splitting as hydrocodes do — an explicit Lagrangian phase
//! (Eq 8–11) followed by an advection (remap) phase (Eq 12) back onto the fixed grid (w = 0).
//! See `spec/fluid.md` for every closure and the test that checks it.
//!
//! Naming: fields with a `0` suffix are at the start of the step (time n); `_half` at n + ½;
//! v̄ is the time-centred nodal velocity (v⁰ + v¹)/2, formed where it is used (not stored).
//! Element fields (`rho`, `e`, `p`) live at element centres, velocities and masses at nodes (see
//! `grid` for numbering).
//!
//! One step ([`Fluid::step`]):
//! 1. forces (`lagrange`): one-point quadrature of Eq 5 + artificial viscosity + hourglass, with
//!    the predictor pressure p^{n+½}; nodal masses from the elements; external forces added;
//! 2. velocities v¹ = v⁰ + Δt F / m (Eq 8), then velocity boundary conditions (Eq 6, walls);
//! 3. volume fluxes Δt A v̄·n through the fixed faces; density from ρJ = ρ₀ (Eq 10–11) and energy
//!    from Eq 9 with the work of the same fluxes (so the Lagrangian phase conserves total energy);
//! 4. advection (`advection`): directional sweeps x, y, z (odd steps z, y, x) of mass, energy and
//!    nodal momentum, donor cell or Van Leer (Eq 12); the remap's kinetic-energy loss returned
//!    to internal energy (default, spec/closures.md C30); ambient elements reset; the EOS; the
//!    stable step of the state left, kept for [`Fluid::stable_dt`] (spec/fluid.md, "When the
//!    stable step is computed").

// Index loops mirror the index notation of the equations (components c, axes d, local nodes a).
#![allow(clippy::needless_range_loop)]

pub mod advection;
pub mod boundary;
pub mod config;
pub mod eos;
pub mod exact;
pub mod grid;
pub mod lagrange;
pub mod stress;
pub mod timestep;
pub mod timing;

pub use config::{
    AdvectionScheme, ArtificialViscositySpec, BoundariesSpec, BoundarySpec, FluidSpec, GasSpec, GridSpec, InflowSpec,
    OutflowSpec, PerturbationSpec, PerturbedField, RegionSpec, StateSpec, WaveShape,
};
pub use eos::IdealGas;
pub use grid::{shape_functions, Grid};
pub use timestep::{StableDt, StableLimit};

use crate::error::{Error, FieldError};

/// Body sources added to the Lagrangian phase, for manufactured solutions and body forces.
pub trait Source {
    /// Momentum source f [N/m³] at point `x` and time `t` (added to Eq 8).
    fn momentum(&self, x: [f64; 3], t: f64) -> [f64; 3];
    /// Internal-energy source [W/m³] at `x`, `t` (added to Eq 9).
    fn energy(&self, x: [f64; 3], t: f64) -> f64;
}

/// Conserved totals of the fluid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Totals {
    /// Σ ρ V \[kg\].
    pub mass: f64,
    /// Σ m_n v_n over nodes [kg m/s].
    pub momentum: [f64; 3],
    /// Σ ρ V e \[J\] (plus the remap's pending kinetic-energy return, see [`Fluid::totals`]).
    pub energy_internal: f64,
    /// Σ ½ m_n |v_n|² over nodes \[J\].
    pub energy_kinetic: f64,
}

impl Totals {
    /// Internal plus kinetic energy \[J\].
    pub fn energy_total(&self) -> f64 {
        self.energy_internal + self.energy_kinetic
    }
}

/// Where and why the state went bad.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnosis {
    /// Element index (or node index when `node` is true).
    pub index: usize,
    /// True when `index` is a node.
    pub node: bool,
    /// Element centre or node position \[m\].
    pub position: [f64; 3],
    /// What was found, e.g. `density = -1e-3`.
    pub what: String,
}

impl std::fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [x, y, z] = self.position;
        let kind = if self.node { "node" } else { "element" };
        write!(f, "{} at {kind} {} ({x:.6e}, {y:.6e}, {z:.6e}) m", self.what, self.index)
    }
}

/// The Eulerian fluid: grid, state and scratch buffers (allocated once in [`Fluid::new`]).
#[derive(Debug, Clone)]
pub struct Fluid {
    pub(crate) grid: Grid,
    pub(crate) gas: IdealGas,
    /// Dynamic viscosity μ [Pa s].
    pub(crate) mu: f64,
    pub(crate) scheme: AdvectionScheme,
    pub(crate) energy_conserving: bool,
    pub(crate) c_lin: f64,
    pub(crate) c_quad: f64,
    pub(crate) c_hg: f64,
    /// Face conditions x_min, x_max, y_min, y_max, z_min, z_max.
    pub(crate) bc: [BoundarySpec; 6],
    /// Elements held at (ρ, e).
    pub(crate) ambient: Vec<(usize, f64, f64)>,
    /// Nodes of each face (empty for periodic faces).
    pub(crate) face_nodes: [Vec<usize>; 6],
    /// Outflow traction as nodal forces per step: (node, force [N]).
    pub(crate) outflow_force: Vec<(usize, [f64; 3])>,

    // Element fields.
    /// Density ρ [kg/m³].
    pub(crate) rho: Vec<f64>,
    /// Specific internal energy e [J/kg].
    pub(crate) e: Vec<f64>,
    /// Pressure p [Pa] (kept equal to the EOS of ρ, e between steps).
    pub(crate) p: Vec<f64>,
    /// Predictor pressure plus artificial viscosity, p^{n+½} + q [Pa], of the step (the only
    /// combination the Lagrangian phase uses: one array instead of two).
    pub(crate) pq_half: Vec<f64>,
    /// Viscous stress τ(v⁰) [Pa], when μ > 0.
    pub(crate) tau: Vec<[f64; 6]>,
    /// Hourglass coefficient a_h [kg/s] of the step, when Q_hg > 0 (h_α(v⁰) is rebuilt from v⁰).
    pub(crate) hg: Vec<f64>,

    // Node fields.
    /// Velocity [m/s], component-major.
    pub(crate) v: [Vec<f64>; 3],
    /// Velocity at the start of the step.
    pub(crate) v0: [Vec<f64>; 3],
    /// Lumped mass [kg].
    pub(crate) mass: Vec<f64>,
    /// Internal force of the step [N] and lumped mass [kg] being assembled, per node
    /// (fx, fy, fz, m): interleaved because the element loop scatters all four to the same node.
    /// Free once the velocities are updated: the kinetic-energy return of the advection uses
    /// its first two entries as its per-node scratch (`advection::kinetic_energy_shares`; 16 B
    /// per node less, spec/performance.md).
    pub(crate) force: Vec<[f64; 4]>,
    /// External forces added by the caller for the next step [N]; cleared by each step. Empty
    /// until the first `add_nodal_force` (a fluid without a coupling never needs them: 24 B per
    /// node less).
    pub(crate) ext: [Vec<f64>; 3],
    /// Kinetic energy lost by the momentum remap during the step [J], per node; between steps
    /// the part not yet returned to internal energy (C30; counted in `totals`).
    pub(crate) dke: Vec<f64>,

    // Faces and advection scratch.
    /// Volume swept through each face in the step [m³], per axis (positive along +axis).
    pub(crate) vol_flux: [Vec<f64>; 3],
    /// Mass flux of the current sweep through each face of its axis [kg].
    pub(crate) mass_flux: Vec<f64>,
    /// Element masses after the current sweep [kg].
    pub(crate) post_mass: Vec<f64>,
    pub(crate) mom_lines: Vec<advection::LineScratch>,
    pub(crate) cell_lines: Vec<advection::CellLine>,

    /// Simulated time [s].
    pub(crate) time: f64,
    /// Time at which velocity boundary conditions are evaluated (t + Δt during a step).
    pub(crate) t_bc: f64,
    /// Steps taken.
    pub(crate) steps: u64,
    /// Wall-clock time per phase (timing report only).
    pub(crate) timing: timing::PhaseTimes,
    /// Set by the last step's EOS pass: every element had finite ρ > 0, p > 0 and finite e
    /// ([`Fluid::check_step`]).
    pub(crate) step_ok: bool,
    /// The stable step of the state the last step's advection left, computed in its last pass, or
    /// of the initial state (kept by `Fluid::new`); [`Fluid::stable_dt`] returns it. `None` once
    /// anything may have changed ρ, e, p or v since (every method that writes them clears it).
    pub(crate) stable: Option<StableDt>,
}

impl Fluid {
    /// Builds the fluid of a validated spec (the spec is validated again; the first bad field is
    /// returned as [`Error::Domain`] — call [`FluidSpec::validate`] first to report them all).
    pub fn new(spec: &FluidSpec) -> Result<Fluid, Error> {
        let mut errs: Vec<FieldError> = Vec::new();
        spec.validate("fluid", &mut errs);
        if let Some(e) = errs.into_iter().next() {
            return Err(Error::Domain(e));
        }
        let g = &spec.grid;
        let bc = spec.boundaries.faces().map(|b| b.clone());
        let periodic = [0, 1, 2].map(|d| matches!(bc[2 * d], BoundarySpec::Periodic));
        let grid = Grid::new(g.origin, g.lengths, [g.nx, g.ny, g.nz], periodic);
        let gas = IdealGas { gamma: spec.gas.gamma };
        let ne = grid.num_elements();
        let nn = grid.num_nodes();
        let zeros_n = || vec![0.0; nn];
        let faces = [0, 1, 2].map(|d| {
            let mut n = grid.n;
            n[d] += 1;
            n[0] * n[1] * n[2]
        });
        let max_faces = faces.iter().copied().max().unwrap_or(0);
        let mut f = Fluid {
            gas,
            mu: spec.gas.viscosity,
            scheme: spec.advection,
            energy_conserving: spec.energy_conserving,
            c_lin: spec.artificial_viscosity.linear,
            c_quad: spec.artificial_viscosity.quadratic,
            c_hg: spec.hourglass,
            bc,
            ambient: Vec::new(),
            face_nodes: Default::default(),
            outflow_force: Vec::new(),
            rho: vec![0.0; ne],
            e: vec![0.0; ne],
            p: vec![0.0; ne],
            v: [zeros_n(), zeros_n(), zeros_n()],
            mass: zeros_n(),
            dke: zeros_n(),
            ext: Default::default(),
            // The step's buffers are allocated after `initialise`, whose temporaries would
            // otherwise set the run's peak memory (35 B per element at 96³, spec/performance.md).
            pq_half: Vec::new(),
            tau: Vec::new(),
            hg: Vec::new(),
            v0: Default::default(),
            force: Vec::new(),
            vol_flux: Default::default(),
            mass_flux: Vec::new(),
            post_mass: Vec::new(),
            mom_lines: vec![advection::LineScratch::new(grid.n.iter().copied().max().unwrap_or(1)); advection::BLOCK],
            cell_lines: vec![advection::CellLine::new(grid.n.iter().copied().max().unwrap_or(1)); advection::BLOCK],
            time: 0.0,
            t_bc: 0.0,
            steps: 0,
            timing: Default::default(),
            step_ok: false,
            stable: None,
            grid,
        };
        f.initialise(spec);
        f.pq_half = vec![0.0; ne];
        if spec.gas.viscosity > 0.0 {
            f.tau = vec![[0.0; 6]; ne];
        }
        if spec.hourglass > 0.0 {
            f.hg = vec![0.0; ne];
        }
        f.v0 = [zeros_n(), zeros_n(), zeros_n()];
        f.force = vec![[0.0; 4]; nn];
        f.vol_flux = faces.map(|n| vec![0.0; n]);
        f.mass_flux = vec![0.0; max_faces];
        f.post_mass = vec![0.0; ne];
        // The initial state's stable step, once: the run and the scene's checks ask for it
        // several times before the first step (7 passes of their own at 96³, spec/performance.md).
        f.stable = Some(f.stable_dt_now());
        Ok(f)
    }

    /// Number of element slots at node `n` (1, 2, 4 or 8: 2 per axis, 1 on a non-periodic
    /// face), as an exact float.
    pub(crate) fn node_slots(&self, n: usize) -> f64 {
        let g = &self.grid;
        let ijk = g.node_ijk(n);
        (0..3).map(|d| if !g.periodic[d] && (ijk[d] == 0 || ijk[d] == g.n[d]) { 1.0 } else { 2.0 }).product()
    }

    /// Lumped (dual-cell) volume of node `n` [m³]: V/8 per element slot, summed slot by slot as
    /// an assembly over the elements would (computed when needed, not stored: only body sources
    /// use it).
    pub(crate) fn node_volume(&self, n: usize) -> f64 {
        let v8 = 0.125 * self.grid.volume();
        (0..self.node_slots(n) as usize).fold(0.0, |s, _| s + v8)
    }

    fn initialise(&mut self, spec: &FluidSpec) {
        let gamma = self.gas.gamma;
        let ne = self.grid.num_elements();
        let mut p = vec![0.0; ne];
        let mut vel = vec![[0.0; 3]; ne];
        for el in 0..ne {
            let x = self.grid.element_centre(el);
            let mut s = spec.initial.clone();
            for r in &spec.regions {
                if r.contains(x) {
                    s = r.state();
                }
            }
            self.rho[el] = s.rho;
            p[el] = s.pressure(gamma);
            vel[el] = s.velocity;
        }
        for pert in &spec.perturbations {
            match pert.field {
                PerturbedField::Rho | PerturbedField::P => {
                    for el in 0..ne {
                        let dv = pert.value(self.grid.element_centre(el), self.grid.origin);
                        match pert.field {
                            PerturbedField::Rho => self.rho[el] += dv,
                            _ => p[el] += dv,
                        }
                    }
                }
                _ => {}
            }
        }
        for el in 0..ne {
            self.e[el] = self.gas.energy(self.rho[el], p[el]);
        }
        // Node velocity: average of the initial velocities of the adjacent elements.
        let nn = self.grid.num_nodes();
        for (el, ve) in vel.iter().enumerate() {
            for node in self.grid.element_nodes(el) {
                for c in 0..3 {
                    self.v[c][node] += ve[c];
                }
            }
        }
        drop(vel);
        for node in 0..nn {
            let x = self.grid.node_position(node);
            let count = self.node_slots(node);
            for c in 0..3 {
                self.v[c][node] /= count;
            }
            for pert in &spec.perturbations {
                let c = match pert.field {
                    PerturbedField::Vx => 0,
                    PerturbedField::Vy => 1,
                    PerturbedField::Vz => 2,
                    _ => continue,
                };
                self.v[c][node] += pert.value(x, self.grid.origin);
            }
        }
        for r in &spec.ambient {
            let s = r.state();
            let e = self.gas.energy(s.rho, s.pressure(gamma));
            for el in 0..ne {
                if r.contains(self.grid.element_centre(el)) {
                    self.ambient.push((el, s.rho, e));
                }
            }
        }
        self.ambient.sort_by_key(|a| a.0);
        self.ambient.dedup_by_key(|a| a.0);
        self.build_face_nodes();
        self.build_outflow_forces();
        self.apply_ambient();
        self.apply_velocity_bcs(false);
        self.update_pressure();
        self.update_nodal_mass();
    }

    /// Recomputes p from ρ and e in every element (the initial state and the setters; a step's
    /// EOS is in the advection's last pass, `finish_state`, with the state check).
    pub(crate) fn update_pressure(&mut self) {
        self.stable = None;
        let gas = self.gas;
        for ((p, &r), &e) in self.p.iter_mut().zip(&self.rho).zip(&self.e) {
            *p = gas.pressure(r, e);
        }
    }

    /// Lumped nodal masses m_n = Σ ρ_e V / 8 over the element slots of each node.
    pub(crate) fn update_nodal_mass(&mut self) {
        self.mass.iter_mut().for_each(|m| *m = 0.0);
        let g = &self.grid;
        let v8 = 0.125 * g.volume();
        let [nx, ny, nz] = g.n;
        let px = &g.plane[0];
        // The element order of `el` and each element's nodes in local order, as
        // Grid::element_nodes gives them (its map over offsets took 90 % of this pass), so the
        // sums are the same to the bit.
        for k in 0..nz {
            for j in 0..ny {
                let rows = g.node_rows(j, k);
                for i in 0..nx {
                    let m = v8 * self.rho[i + nx * (j + ny * k)];
                    for node in rows.nodes(px[i], px[i + 1]) {
                        self.mass[node] += m;
                    }
                }
            }
        }
    }

    /// One whole step of length `dt` \[s\]: Lagrangian phase, then advection.
    pub fn step(&mut self, dt: f64) {
        self.step_impl(dt, None);
    }

    /// One step with body sources (manufactured solutions): f in Eq 8, an energy source in Eq 9,
    /// both evaluated at t + Δt/2.
    pub fn step_with_sources(&mut self, dt: f64, source: &dyn Source) {
        self.step_impl(dt, Some(source));
    }

    fn step_impl(&mut self, dt: f64, source: Option<&dyn Source>) {
        self.lagrange_forces(dt, source);
        // External nodal forces (Fluid::add_nodal_force) enter here; a coupling does not: it
        // splits the step and adds impulses to v* (`model::Model::step`, spec/coupling.md).
        self.lagrange_velocities(dt, source);
        self.lagrange_volumes(dt, source);
        self.advect();
        self.end_step(dt);
    }

    /// The first phase of a step split around a coupling (`model::Model::step`): the forces of
    /// Eq 5 and 8 from the state at tⁿ and the velocities v* = vⁿ + Δt F / m with their boundary
    /// conditions. Between this and [`Fluid::step_finish`] the nodal velocities are v* and a
    /// coupling may add impulses to them ([`Fluid::add_nodal_impulse`]).
    pub fn step_forces(&mut self, dt: f64) {
        self.lagrange_forces(dt, None);
        self.lagrange_velocities(dt, None);
    }

    /// The second phase: the velocity boundary conditions again (an impulse does not move a held
    /// node), v̄ = (vⁿ + vⁿ⁺¹)/2, then volumes and energy (Eq 9–11), advection (Eq 12), the clock.
    /// With no impulse in between, `step_forces` + `step_finish` is [`Fluid::step`] exactly.
    pub fn step_finish(&mut self, dt: f64) {
        self.step_volumes(dt);
        self.step_advect(dt);
    }

    /// The first half of [`Fluid::step_finish`]: the velocity boundary conditions again,
    /// v̄ = (vⁿ + vⁿ⁺¹)/2, volumes, density and energy (Eq 9–11).
    pub fn step_volumes(&mut self, dt: f64) {
        self.apply_velocity_bcs(false);
        self.lagrange_volumes(dt, None);
    }

    /// The second half of [`Fluid::step_finish`]: advection (Eq 12), the remapped state's nodal
    /// masses, the clock.
    pub fn step_advect(&mut self, dt: f64) {
        self.advect();
        // The masses of the remapped state, so that an impulse given now (a wall's last one)
        // changes the momentum by exactly J.
        self.update_nodal_mass();
        self.end_step(dt);
    }

    /// Adds an impulse [N s] to `node` between [`Fluid::step_forces`] and [`Fluid::step_finish`]:
    /// its velocity changes by J / m with the step's nodal mass (the mass of the velocity update).
    pub fn add_nodal_impulse(&mut self, node: usize, j: [f64; 3]) {
        self.step_ok = false;
        self.stable = None;
        for c in 0..3 {
            self.v[c][node] += j[c] / self.mass[node];
        }
    }

    /// Volume swept through each face of axis `d` in the last step, Δt A v̄·n \[m³\] (positive along
    /// +axis; faces numbered as the elements, with one more plane along `d`).
    pub fn face_volume_flux(&self, d: usize) -> &[f64] {
        &self.vol_flux[d]
    }

    /// Last part of a step driven through the split methods: advances the time by `dt` and the
    /// step count (which alternates the sweep order). [`Fluid::step`] calls it itself.
    pub fn end_step(&mut self, dt: f64) {
        self.time += dt;
        self.steps += 1;
    }

    /// Adds an external force \[N\] to `node` for the next step (Eq 21's N_i F); cleared by the step.
    pub fn add_nodal_force(&mut self, node: usize, f: [f64; 3]) {
        if self.ext[0].is_empty() {
            self.ext = [0, 1, 2].map(|_| vec![0.0; self.grid.num_nodes()]);
        }
        for c in 0..3 {
            self.ext[c][node] += f[c];
        }
    }

    /// Wall-clock time spent in each phase so far (the timing report).
    pub fn timing(&self) -> &timing::PhaseTimes {
        &self.timing
    }
    /// Mutable phase times, for callers that time `stable_dt` and `check_state` themselves.
    pub fn timing_mut(&mut self) -> &mut timing::PhaseTimes {
        &mut self.timing
    }
    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }
    /// The gas.
    pub fn gas(&self) -> IdealGas {
        self.gas
    }
    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Element densities [kg/m³].
    pub fn density(&self) -> &[f64] {
        &self.rho
    }
    /// Element specific internal energies [J/kg].
    pub fn energy(&self) -> &[f64] {
        &self.e
    }
    /// Element pressures \[Pa\].
    pub fn pressure(&self) -> &[f64] {
        &self.p
    }
    /// Nodal velocity component `c` (0 = x) [m/s].
    pub fn velocity(&self, c: usize) -> &[f64] {
        &self.v[c]
    }
    /// Velocity of node `n` [m/s].
    pub fn node_velocity(&self, n: usize) -> [f64; 3] {
        [self.v[0][n], self.v[1][n], self.v[2][n]]
    }
    /// Time-centred velocity (vⁿ + vⁿ⁺¹)/2 of node `n` in the current step [m/s], valid between
    /// [`Fluid::lagrange_velocities`] and the advection (formed from v⁰ and v, not stored).
    pub fn node_velocity_mid(&self, n: usize) -> [f64; 3] {
        [0, 1, 2].map(|c| 0.5 * (self.v0[c][n] + self.v[c][n]))
    }
    /// The velocity components the fluid's own conditions hold at node `n` (all three on an inflow
    /// face, the normal one on a wall face): what the velocity conditions set again after an
    /// impulse, so that an impulse does not move them.
    pub fn held_components(&self, n: usize) -> [bool; 3] {
        let g = &self.grid;
        let ijk = g.node_ijk(n);
        let mut held = [false; 3];
        for d in 0..3 {
            if g.periodic[d] {
                continue;
            }
            for (side, on) in [(0, ijk[d] == 0), (1, ijk[d] == g.n[d])] {
                match &self.bc[2 * d + side] {
                    BoundarySpec::Inflow(_) if on => held = [true; 3],
                    BoundarySpec::Wall if on => held[d] = true,
                    _ => {}
                }
            }
        }
        held
    }
    /// Lumped mass of node `n` \[kg\].
    pub fn node_mass(&self, n: usize) -> f64 {
        self.mass[n]
    }
    /// Position of node `n` \[m\].
    pub fn node_position(&self, n: usize) -> [f64; 3] {
        self.grid.node_position(n)
    }
    /// The 8 nodes of element `e` (local order of `grid`).
    pub fn element_nodes(&self, e: usize) -> [usize; 8] {
        self.grid.element_nodes(e)
    }
    /// Element containing `x` and the isoparametric coordinates of `x` in it.
    pub fn locate(&self, x: [f64; 3]) -> Option<(usize, [f64; 3])> {
        self.grid.locate(x)
    }
    /// Velocity interpolated at `x` with the trilinear shape functions (Eq 21's master node).
    pub fn velocity_at(&self, x: [f64; 3]) -> Option<[f64; 3]> {
        let (el, xi) = self.grid.locate(x)?;
        let n = shape_functions(xi);
        let nodes = self.grid.element_nodes(el);
        let mut v = [0.0; 3];
        for a in 0..8 {
            for (c, vc) in v.iter_mut().enumerate() {
                *vc += n[a] * self.v[c][nodes[a]];
            }
        }
        Some(v)
    }

    /// Sets the state of element `el`: density [kg/m³] and specific internal energy [J/kg].
    /// Nodal masses follow at the next step (or call [`Fluid::set_elements_with`]).
    pub fn set_element_state(&mut self, el: usize, rho: f64, e: f64) {
        self.step_ok = false;
        self.stable = None;
        self.rho[el] = rho;
        self.e[el] = e;
        self.p[el] = self.gas.pressure(rho, e);
    }

    /// Sets the state of every element from a function of the element centre returning (ρ, e).
    pub fn set_elements_with(&mut self, f: impl Fn([f64; 3]) -> (f64, f64)) {
        self.step_ok = false;
        self.stable = None;
        for el in 0..self.grid.num_elements() {
            let (r, e) = f(self.grid.element_centre(el));
            self.rho[el] = r;
            self.e[el] = e;
        }
        self.update_pressure();
        self.update_nodal_mass();
    }

    /// Sets every nodal velocity from a function of the node position (boundary conditions are
    /// re-applied).
    pub fn set_velocities_with(&mut self, f: impl Fn([f64; 3]) -> [f64; 3]) {
        self.step_ok = false;
        self.stable = None;
        for n in 0..self.grid.num_nodes() {
            let v = f(self.grid.node_position(n));
            for (c, vc) in v.iter().enumerate() {
                self.v[c][n] = *vc;
            }
        }
        self.t_bc = self.time;
        self.apply_velocity_bcs(false);
    }

    /// Fields of each element centre: x, y, z \[m\], ρ [kg/m³], p \[Pa\], e [J/kg], vx, vy, vz [m/s].
    /// The element velocity is the plain average of its 8 nodal velocities.
    pub fn element_fields(&self) -> impl Iterator<Item = [f64; 9]> + '_ {
        (0..self.grid.num_elements()).map(move |el| {
            let [x, y, z] = self.grid.element_centre(el);
            let v = self.element_velocity(el);
            [x, y, z, self.rho[el], self.p[el], self.e[el], v[0], v[1], v[2]]
        })
    }

    /// Average of the 8 nodal velocities of element `el` [m/s].
    pub fn element_velocity(&self, el: usize) -> [f64; 3] {
        let nodes = self.grid.element_nodes(el);
        [0, 1, 2].map(|c| 0.125 * nodes.iter().map(|&n| self.v[c][n]).sum::<f64>())
    }

    /// Conserved totals (nodal masses recomputed from the element densities). The internal
    /// energy includes the kinetic energy the remap has lost but not yet returned (C30; ≤ 0,
    /// usually exactly 0).
    pub fn totals(&self) -> Totals {
        let vol = self.grid.volume();
        let mut mass = 0.0;
        let mut ei: f64 = self.dke.iter().sum();
        for (r, e) in self.rho.iter().zip(&self.e) {
            mass += r * vol;
            ei += r * vol * e;
        }
        let mut m_node = vec![0.0; self.grid.num_nodes()];
        for el in 0..self.grid.num_elements() {
            for n in self.grid.element_nodes(el) {
                m_node[n] += 0.125 * vol * self.rho[el];
            }
        }
        let mut mom = [0.0; 3];
        let mut ek = 0.0;
        for (n, m) in m_node.iter().enumerate() {
            let mut v2 = 0.0;
            for c in 0..3 {
                mom[c] += m * self.v[c][n];
                v2 += self.v[c][n] * self.v[c][n];
            }
            ek += 0.5 * m * v2;
        }
        Totals { mass, momentum: mom, energy_internal: ei, energy_kinetic: ek }
    }

    /// [`Fluid::check_state`] after a step: the element half folded into the step's EOS pass
    /// (`step_ok`), the velocities in one zipped pass (x + y + z is finite only if all three
    /// are; an overflow merely runs the full check). Any doubt, including a state changed since
    /// by the `set_` methods, runs the full check, which names the first bad element or node.
    pub fn check_step(&self) -> Result<(), Diagnosis> {
        let [vx, vy, vz] = &self.v;
        let finite = || vx.iter().zip(vy).zip(vz).all(|((x, y), z)| (x + y + z).is_finite());
        if self.step_ok && finite() {
            Ok(())
        } else {
            self.check_state()
        }
    }

    /// Finds the first element with a non-finite or non-positive density or pressure (or a
    /// non-finite internal energy), or the first node with a non-finite velocity.
    pub fn check_state(&self) -> Result<(), Diagnosis> {
        for el in 0..self.grid.num_elements() {
            let (r, p, e) = (self.rho[el], self.p[el], self.e[el]);
            let what = if !(r.is_finite() && r > 0.0) {
                Some(format!("density = {r:e} kg/m³"))
            } else if !(p.is_finite() && p > 0.0) {
                Some(format!("pressure = {p:e} Pa"))
            } else if !e.is_finite() {
                Some(format!("internal energy = {e:e} J/kg"))
            } else {
                None
            };
            if let Some(what) = what {
                return Err(Diagnosis { index: el, node: false, position: self.grid.element_centre(el), what });
            }
        }
        for n in 0..self.grid.num_nodes() {
            let v = self.node_velocity(n);
            if !v.iter().all(|x| x.is_finite()) {
                return Err(Diagnosis {
                    index: n,
                    node: true,
                    position: self.grid.node_position(n),
                    what: format!("velocity = ({:e}, {:e}, {:e}) m/s", v[0], v[1], v[2]),
                });
            }
        }
        Ok(())
    }

    /// VTK points: the full `(nx+1)(ny+1)(nz+1)` lattice (periodic node planes duplicated),
    /// x fastest.
    pub fn vtk_points(&self) -> Vec<[f64; 3]> {
        let g = &self.grid;
        let mut pts = Vec::with_capacity((g.n[0] + 1) * (g.n[1] + 1) * (g.n[2] + 1));
        for k in 0..=g.n[2] {
            for j in 0..=g.n[1] {
                for i in 0..=g.n[0] {
                    pts.push([
                        g.origin[0] + i as f64 * g.h[0],
                        g.origin[1] + j as f64 * g.h[1],
                        g.origin[2] + k as f64 * g.h[2],
                    ]);
                }
            }
        }
        pts
    }

    /// For each VTK point, the fluid node it shows.
    pub fn vtk_point_nodes(&self) -> Vec<usize> {
        let g = &self.grid;
        let mut out = Vec::with_capacity((g.n[0] + 1) * (g.n[1] + 1) * (g.n[2] + 1));
        for k in 0..=g.n[2] {
            for j in 0..=g.n[1] {
                for i in 0..=g.n[0] {
                    out.push(g.node(i, j, k));
                }
            }
        }
        out
    }

    /// VTK_HEXAHEDRON connectivity (indices into [`Fluid::vtk_points`]), one per element in
    /// element order.
    pub fn vtk_cells(&self) -> Vec<[usize; 8]> {
        let g = &self.grid;
        let (px, py) = (g.n[0] + 1, g.n[1] + 1);
        (0..g.num_elements())
            .map(|el| {
                let [i, j, k] = g.elem_ijk(el);
                grid::OFFSET.map(|o| (i + o[0]) + px * ((j + o[1]) + py * (k + o[2])))
            })
            .collect()
    }
}
