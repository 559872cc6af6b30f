//! The fluid step of spec/fluid.md ("Discretisation": Lagrangian phase, then the total-energy
//! conserving Van Leer remap of C30) for a grid that is one element across two axes, written out
//! from the spec with no code of the crate. The reduction is exact where the two transverse axes
//! have one element with walls or periodic faces, the state depends on the long axis only and the
//! transverse velocities are 0: then every node of one plane across the long axis has the same
//! velocity, the hourglass modes have h_α = 0 (each Γ_α sums to zero over the four corners of a
//! face), the transverse sweeps are skipped (spec: one element, periodic or wall faces), and the
//! transverse stable-step terms h/(Q + √(Q² + c²)) carry no flow speed, so with equal h (the
//! bundled scenes) they are not smaller than the long axis's. Every quantity below is that of one
//! plane of nodes: its mass ½ (M_{k−1} + M_k), its force A (P_{k−1} − P_k), and the history's sums
//! (Σ m v, Σ ½ m v²) are sums over planes.

/// The monotonised-central limited slope (Van Leer 1977); 0 at extrema.
fn mc(dm: f64, dp: f64) -> f64 {
    if dm * dp <= 0.0 {
        return 0.0;
    }
    dm.signum() * (2.0 * dm.abs()).min(2.0 * dp.abs()).min((dm + dp).abs() / 2.0)
}

pub struct Column {
    pub n: usize,
    /// Periodic along the long axis (else slip walls at both ends).
    pub periodic: bool,
    pub h: f64,
    /// Face area across the long axis and element volume.
    pub area: f64,
    pub vol: f64,
    pub gamma: f64,
    pub cl: f64,
    pub cq: f64,
    pub rho: Vec<f64>,
    pub e: Vec<f64>,
    pub p: Vec<f64>,
    /// Nodal velocity along the long axis: n + 1 planes with walls, n when periodic.
    pub v: Vec<f64>,
    /// The held-back kinetic-energy deficits R_a of C30.
    pub held: Vec<f64>,
    // The step in progress: element masses and p^{n+½} + q of the Lagrangian phase, vⁿ.
    m_el: Vec<f64>,
    ptot: Vec<f64>,
    v_old: Vec<f64>,
}

impl Column {
    pub fn new(n: usize, periodic: bool, h: f64, area: f64, gamma: f64, state: impl Fn(f64) -> (f64, f64)) -> Column {
        let nn = if periodic { n } else { n + 1 };
        let mut c = Column {
            n,
            periodic,
            h,
            area,
            vol: h * area,
            gamma,
            cl: 0.06, // spec/fluid.md defaults: C_l = 0.06, C_q = 1.5
            cq: 1.5,
            rho: vec![0.0; n],
            e: vec![0.0; n],
            p: vec![0.0; n],
            v: vec![0.0; nn],
            held: vec![0.0; nn],
            m_el: vec![],
            ptot: vec![],
            v_old: vec![],
        };
        for i in 0..n {
            let (r, p) = state((i as f64 + 0.5) * h);
            c.rho[i] = r;
            c.p[i] = p;
            c.e[i] = p / ((gamma - 1.0) * r);
        }
        c
    }

    pub fn nodes(&self) -> usize {
        self.v.len()
    }

    /// The nodes of element i (left, right).
    pub fn el_nodes(&self, i: usize) -> (usize, usize) {
        (i, (i + 1) % self.nodes())
    }

    /// ½ (q_{k−1} + q_k) of an element quantity at node k (missing elements at walls count 0).
    fn at_node(&self, q: &[f64], k: usize) -> f64 {
        let n = self.n;
        let (left, right) = if self.periodic {
            (q[(k + n - 1) % n], q[k % n])
        } else {
            (if k > 0 { q[k - 1] } else { 0.0 }, if k < n { q[k] } else { 0.0 })
        };
        0.5 * (left + right)
    }

    pub fn masses(&self) -> Vec<f64> {
        self.rho.iter().map(|r| r * self.vol).collect()
    }

    pub fn node_mass(&self, k: usize) -> f64 {
        self.at_node(&self.masses(), k)
    }

    /// The raw stable step of C80/C81 (the long axis; see the module comment).
    pub fn stable_dt(&self) -> f64 {
        let mut dt = f64::INFINITY;
        for i in 0..self.n {
            let (a, b) = self.el_nodes(i);
            let c = (self.gamma * self.p[i] / self.rho[i]).sqrt();
            let div = (self.v[b] - self.v[a]) / self.h;
            // l = Σ h_d |L_dd| / Σ |L_dd| = h: only the long axis's L_dd is non-zero.
            // β = 0.75 on the quadratic term (spec/fluid.md "Stable time step", C81).
            let q = self.cl * c + 0.75 * self.cq * self.cq * self.h * (-div).max(0.0);
            let vmax = self.v[a].abs().max(self.v[b].abs());
            dt = dt.min(self.h / (q + (q * q + c * c).sqrt() + vmax));
        }
        dt
    }

    /// Lagrangian phase, steps 1–2: q from vⁿ, the predictor to p^{n+½}, v* = vⁿ + Δt F/m, walls.
    pub fn forces_and_velocities(&mut self, dt: f64) {
        let (n, h, a, vol, g) = (self.n, self.h, self.area, self.vol, self.gamma);
        self.m_el = self.masses();
        self.ptot = vec![0.0; n];
        for i in 0..n {
            let (l, r) = self.el_nodes(i);
            let div = (self.v[r] - self.v[l]) / h;
            let c = (g * self.p[i] / self.rho[i]).sqrt();
            let q =
                if div < 0.0 { self.rho[i] * h * (self.cq * self.cq * h * div * div - self.cl * c * div) } else { 0.0 };
            // The predictor: V^{n+½} = V + ½Δt Σ A v·n with vⁿ, e^{n+½} = eⁿ − (pⁿ + q) ΔV/m.
            let dv_half = 0.5 * dt * a * (self.v[r] - self.v[l]);
            let e_half = self.e[i] - (self.p[i] + q) * dv_half / self.m_el[i];
            let rho_half = self.m_el[i] / (vol + dv_half);
            self.ptot[i] = (g - 1.0) * rho_half * e_half + q;
        }
        self.v_old = self.v.clone();
        for k in 0..self.nodes() {
            let (left, right) = if self.periodic {
                (self.ptot[(k + n - 1) % n], self.ptot[k])
            } else if k == 0 || k == n {
                continue; // walls: v = 0
            } else {
                (self.ptot[k - 1], self.ptot[k])
            };
            let f = a * (left - right);
            self.v[k] += dt * f / self.at_node(&self.m_el, k);
        }
    }

    /// The mass of the current step's velocity update at node k (state n).
    pub fn step_mass(&self, k: usize) -> f64 {
        self.at_node(&self.m_el, k)
    }

    /// Lagrangian phase, steps 3–4, and the advection phase with the return of C30.
    pub fn finish(&mut self, dt: f64) {
        let (n, a, vol, g) = (self.n, self.area, self.vol, self.gamma);
        let nn = self.nodes();
        if !self.periodic {
            self.v[0] = 0.0;
            self.v[n] = 0.0;
        }
        let m = self.m_el.clone();
        let vbar: Vec<f64> = (0..nn).map(|k| 0.5 * (self.v_old[k] + self.v[k])).collect();
        // Face k lies at node k; its swept volume Δt A v̄.
        let vf: Vec<f64> = (0..nn).map(|k| dt * a * vbar[k]).collect();
        let (mut vl, mut el, mut rl) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let (l, r) = self.el_nodes(i);
            vl[i] = vol + (vf[r] - vf[l]);
            el[i] = self.e[i] - self.ptot[i] * (vl[i] - vol) / m[i];
            rl[i] = m[i] / vl[i];
        }
        // Element neighbours: wrap, or copies of the end cell (zero slope at a wall).
        let periodic = self.periodic;
        let cell = move |k: isize, len: usize| -> usize {
            if periodic {
                k.rem_euclid(len as isize) as usize
            } else {
                k.clamp(0, len as isize - 1) as usize
            }
        };
        let slope = |phi: &[f64], k: usize| {
            let len = phi.len();
            let (km, kp) = (cell(k as isize - 1, len), cell(k as isize + 1, len));
            mc(phi[k] - phi[km], phi[kp] - phi[k])
        };
        // Upwind value + ½(1 − σ)Δ toward the face; the donor is left of the face for flux > 0.
        let face_value = |phi: &[f64], left: usize, right: usize, flux: f64, amount: &dyn Fn(usize) -> f64| {
            if flux > 0.0 {
                phi[left] + 0.5 * (1.0 - flux.abs() / amount(left)) * slope(phi, left)
            } else {
                phi[right] - 0.5 * (1.0 - flux.abs() / amount(right)) * slope(phi, right)
            }
        };
        // Mass and energy fluxes through face k (between elements k − 1 and k).
        let (mut mf, mut ef) = (vec![0.0; nn], vec![0.0; nn]);
        for k in 0..nn {
            if !periodic && (k == 0 || k == n) {
                continue; // a wall: no flux
            }
            let (left, right) = ((k + n - 1) % n, k % n);
            let rf = face_value(&rl, left, right, vf[k], &|d| vl[d]);
            mf[k] = vf[k] * rf;
            let e_face = face_value(&el, left, right, mf[k], &|d| rl[d] * vl[d]);
            ef[k] = mf[k] * e_face;
        }
        let mut m_new = vec![0.0; n];
        for i in 0..n {
            let (l, r) = self.el_nodes(i);
            let pre = rl[i] * vl[i];
            m_new[i] = pre + mf[l] - mf[r];
            self.rho[i] = m_new[i] / vol;
            self.e[i] = (pre * el[i] + ef[l] - ef[r]) / m_new[i];
        }
        // Momentum: nf[k] through the dual face left of node k = ½ (Mf of element k − 1's faces);
        // with walls the outer faces of the end nodes (index 0 and n + 1) carry the wall's 0.
        let m_pre_el: Vec<f64> = (0..n).map(|i| rl[i] * vl[i]).collect();
        let mpre: Vec<f64> = (0..nn).map(|k| self.at_node(&m_pre_el, k)).collect();
        let mpost: Vec<f64> = (0..nn).map(|k| self.at_node(&m_new, k)).collect();
        let nfaces = if periodic { n } else { n + 2 };
        let mut nf = vec![0.0; nfaces];
        let mut vface = vec![0.0; nfaces];
        let v_l = self.v.clone();
        for f in 0..nfaces {
            let (left, right) = if periodic {
                ((f + n - 1) % n, f)
            } else if f == 0 || f == n + 1 {
                continue;
            } else {
                (f - 1, f)
            };
            // Element `left` lies between nodes `left` and `right`; its faces are faces left, right.
            nf[f] = 0.5 * (mf[left] + mf[right % nn]);
            vface[f] = face_value(&v_l, left, right, nf[f], &|d| mpre[d]);
        }
        let right_face = |k: usize| if periodic { (k + 1) % n } else { k + 1 };
        for k in 0..nn {
            let (fl, fr) = (k, right_face(k));
            let vn = (mpre[k] * v_l[k] + nf[fl] * vface[fl] - nf[fr] * vface[fr]) / mpost[k];
            let (kl, kr) = (0.5 * nf[fl] * vface[fl] * vface[fl], 0.5 * nf[fr] * vface[fr] * vface[fr]);
            self.held[k] += 0.5 * mpre[k] * v_l[k] * v_l[k] + kl - kr - 0.5 * mpost[k] * vn * vn;
            self.v[k] = vn;
        }
        if !periodic {
            for k in [0, n] {
                self.held[k] += 0.5 * mpost[k] * self.v[k] * self.v[k];
                self.v[k] = 0.0;
            }
        }
        // The return of C30.
        let u_el: Vec<f64> = (0..n).map(|i| self.rho[i] * vol * self.e[i]).collect();
        let (mut gk, mut fk) = (vec![0.0; nn], vec![0.0; nn]);
        for k in 0..nn {
            let d = self.held[k];
            if d >= 0.0 {
                gk[k] = d / mpost[k];
                self.held[k] = 0.0;
            } else {
                let u = self.at_node(&u_el, k);
                let t = d.max(-0.5 * u);
                fk[k] = t / u;
                self.held[k] = d - t;
            }
        }
        for i in 0..n {
            let (l, r) = self.el_nodes(i);
            self.e[i] = self.e[i] * (1.0 + 0.5 * (fk[l] + fk[r])) + 0.5 * (gk[l] + gk[r]);
            self.p[i] = (g - 1.0) * self.rho[i] * self.e[i];
        }
    }

    pub fn step(&mut self, dt: f64) {
        self.forces_and_velocities(dt);
        self.finish(dt);
    }

    /// mass, momentum along the axis, internal (with the held-back deficits), kinetic.
    pub fn totals(&self) -> [f64; 4] {
        let m = self.masses();
        let (mut mom, mut kin) = (0.0, 0.0);
        for k in 0..self.nodes() {
            let mk = self.at_node(&m, k);
            mom += mk * self.v[k];
            kin += 0.5 * mk * self.v[k] * self.v[k];
        }
        let internal: f64 = (0..self.n).map(|i| m[i] * self.e[i]).sum::<f64>() + self.held.iter().sum::<f64>();
        [m.iter().sum(), mom, internal, kin]
    }
}
