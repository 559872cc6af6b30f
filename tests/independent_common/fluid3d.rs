//! The fluid step of spec/fluid.md on a box of nx × ny × nz elements with non-periodic faces
//! (walls, inflow with a constant velocity and state, pressure outflow; no periodic axis) and
//! ambient elements,
//! written from the spec with no code of the crate (the channel's golden).

#[derive(Clone, Copy)]
pub enum Bc {
    Wall,
    /// Velocity, and the state (ρ, e) of the gas that enters.
    Inflow([f64; 3], f64, f64),
    Outflow(f64),
}

/// Node signs of the VTK hexahedron.
const S: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

fn mc(du: f64, dd: f64) -> f64 {
    if du * dd > 0.0 {
        (2.0 * du.abs()).min(2.0 * dd.abs()).min(0.5 * (du + dd).abs()).copysign(du)
    } else {
        0.0
    }
}

pub struct Fluid3 {
    pub n: [usize; 3],
    pub h: [f64; 3],
    pub vol: f64,
    pub area: [f64; 3],
    pub gamma: f64,
    pub bc: [Bc; 6],
    pub rho: Vec<f64>,
    pub e: Vec<f64>,
    pub p: Vec<f64>,
    pub v: Vec<[f64; 3]>,
    /// Nodal masses Σ ρV/8 of the current state (the mass of the velocity update).
    pub mass: Vec<f64>,
    pub dke: Vec<f64>,
    pub ambient: Vec<(usize, f64, f64)>,
    pub steps: usize,
    cl: f64,
    cq: f64,
    qhg: f64,
    p_half: Vec<f64>,
    q: Vec<f64>,
    ah: Vec<f64>,
    v0: Vec<[f64; 3]>,
    outflow_force: Vec<(usize, [f64; 3])>,
    faces: Vec<Vec<usize>>,
    en: Vec<[usize; 8]>,
}

impl Fluid3 {
    pub fn new(n: [usize; 3], len: [f64; 3], gamma: f64, bc: [Bc; 6], rho: f64, p: f64, vel: [f64; 3]) -> Fluid3 {
        let h = [len[0] / n[0] as f64, len[1] / n[1] as f64, len[2] / n[2] as f64];
        let ne = n[0] * n[1] * n[2];
        let nn = (n[0] + 1) * (n[1] + 1) * (n[2] + 1);
        let e = p / ((gamma - 1.0) * rho);
        let mut f = Fluid3 {
            n,
            h,
            vol: h[0] * h[1] * h[2],
            area: [h[1] * h[2], h[0] * h[2], h[0] * h[1]],
            gamma,
            bc,
            rho: vec![rho; ne],
            e: vec![e; ne],
            p: vec![0.0; ne],
            v: vec![vel; nn],
            mass: vec![0.0; nn],
            dke: vec![0.0; nn],
            ambient: Vec::new(),
            steps: 0,
            cl: 0.06,
            cq: 1.5,
            qhg: 0.1,
            p_half: vec![0.0; ne],
            q: vec![0.0; ne],
            ah: vec![0.0; ne],
            v0: vec![[0.0; 3]; nn],
            outflow_force: Vec::new(),
            faces: Vec::new(),
            en: Vec::new(),
        };
        f.en = (0..ne).map(|el| f.element_nodes(f.ijk(el))).collect();
        f.faces = (0..6).map(|face| f.face_nodes(face)).collect();
        // Outflow traction −p_out A/4 n on the four nodes of each face element.
        for face in 0..6 {
            if let Bc::Outflow(po) = bc[face] {
                let d = face / 2;
                let sign = if face % 2 == 0 { -1.0 } else { 1.0 };
                let k = if face % 2 == 0 { 0 } else { n[d] - 1 };
                let (a, b) = ((d + 1) % 3, (d + 2) % 3);
                for ia in 0..n[a] {
                    for ib in 0..n[b] {
                        let mut ijk = [0; 3];
                        (ijk[d], ijk[a], ijk[b]) = (k, ia, ib);
                        for (s, node) in S.iter().zip(f.element_nodes(ijk)) {
                            if s[d] == sign {
                                let mut fo = [0.0; 3];
                                fo[d] = -po * f.area[d] / 4.0 * sign;
                                f.outflow_force.push((node, fo));
                            }
                        }
                    }
                }
            }
        }
        f.apply_bcs(false);
        f.eos();
        f.update_mass();
        f
    }

    pub fn node(&self, i: usize, j: usize, k: usize) -> usize {
        i + (self.n[0] + 1) * (j + (self.n[1] + 1) * k)
    }

    pub fn elem(&self, ijk: [usize; 3]) -> usize {
        ijk[0] + self.n[0] * (ijk[1] + self.n[1] * ijk[2])
    }

    pub fn element_nodes(&self, [i, j, k]: [usize; 3]) -> [usize; 8] {
        S.map(|s| self.node(i + (s[0] > 0.0) as usize, j + (s[1] > 0.0) as usize, k + (s[2] > 0.0) as usize))
    }

    fn ijk(&self, el: usize) -> [usize; 3] {
        [el % self.n[0], (el / self.n[0]) % self.n[1], el / (self.n[0] * self.n[1])]
    }

    pub fn num_elements(&self) -> usize {
        self.rho.len()
    }

    /// Adds ambient elements: those whose centre is in [min, max).
    pub fn add_ambient(&mut self, min: [f64; 3], max: [f64; 3], rho: f64, p: f64) {
        let e = p / ((self.gamma - 1.0) * rho);
        for el in 0..self.num_elements() {
            let c = self.centre(el);
            if (0..3).all(|d| c[d] >= min[d] && c[d] < max[d]) {
                self.ambient.push((el, rho, e));
            }
        }
        self.apply_ambient();
        self.eos();
        self.update_mass();
    }

    pub fn centre(&self, el: usize) -> [f64; 3] {
        let ijk = self.ijk(el);
        [0, 1, 2].map(|d| (ijk[d] as f64 + 0.5) * self.h[d])
    }

    fn apply_ambient(&mut self) {
        for &(el, r, e) in &self.ambient {
            self.rho[el] = r;
            self.e[el] = e;
        }
    }

    fn eos(&mut self) {
        for el in 0..self.num_elements() {
            self.p[el] = (self.gamma - 1.0) * self.rho[el] * self.e[el];
        }
    }

    fn update_mass(&mut self) {
        self.mass.iter_mut().for_each(|m| *m = 0.0);
        for el in 0..self.num_elements() {
            let m = 0.125 * self.vol * self.rho[el];
            for node in self.en[el] {
                self.mass[node] += m;
            }
        }
    }

    fn face_nodes(&self, face: usize) -> Vec<usize> {
        let d = face / 2;
        let at = if face % 2 == 0 { 0 } else { self.n[d] };
        let mut out = Vec::new();
        for k in 0..=self.n[2] {
            for j in 0..=self.n[1] {
                for i in 0..=self.n[0] {
                    if [i, j, k][d] == at {
                        out.push(self.node(i, j, k));
                    }
                }
            }
        }
        out
    }

    /// Inflow velocities, then the walls' zero normal velocity (with its kinetic energy counted).
    fn apply_bcs(&mut self, track: bool) {
        for face in 0..6 {
            if let Bc::Inflow(g, _, _) = self.bc[face] {
                for &node in &self.faces[face] {
                    self.v[node] = g;
                }
            }
        }
        for face in 0..6 {
            if let Bc::Wall = self.bc[face] {
                let d = face / 2;
                for &node in &self.faces[face] {
                    let vn = self.v[node][d];
                    if track {
                        self.dke[node] += 0.5 * self.mass[node] * vn * vn;
                    }
                    self.v[node][d] = 0.0;
                }
            }
        }
    }

    /// L_cd = Σ_a v_c,a s_d,a / (4 h_d) of an element from nodal velocities `v`.
    fn gradient(&self, nodes: &[usize; 8], v: &[[f64; 3]]) -> [[f64; 3]; 3] {
        let mut l = [[0.0; 3]; 3];
        for (a, &node) in nodes.iter().enumerate() {
            for c in 0..3 {
                for d in 0..3 {
                    l[c][d] += v[node][c] * S[a][d];
                }
            }
        }
        for c in 0..3 {
            for d in 0..3 {
                l[c][d] *= 0.25 / self.h[d];
            }
        }
        l
    }

    fn length(&self, l: &[[f64; 3]; 3]) -> f64 {
        let w = [l[0][0].abs(), l[1][1].abs(), l[2][2].abs()];
        let s = w[0] + w[1] + w[2];
        if s > 0.0 {
            (w[0] * self.h[0] + w[1] * self.h[1] + w[2] * self.h[2]) / s
        } else {
            self.h[0].min(self.h[1]).min(self.h[2])
        }
    }

    /// The hourglass sums h_α,c = Σ_a Γ_αa v_c,a.
    fn hourglass_sums(nodes: &[usize; 8], v: &[[f64; 3]]) -> [[f64; 3]; 4] {
        let mut hs = [[0.0; 3]; 4];
        for (a, &node) in nodes.iter().enumerate() {
            let s = S[a];
            let gam = [s[1] * s[2], s[0] * s[2], s[0] * s[1], s[0] * s[1] * s[2]];
            for al in 0..4 {
                for c in 0..3 {
                    hs[al][c] += gam[al] * v[node][c];
                }
            }
        }
        hs
    }

    pub fn stable_dt(&self) -> f64 {
        let mut dt = f64::INFINITY;
        for el in 0..self.num_elements() {
            let nodes = self.en[el];
            let l = self.gradient(&nodes, &self.v);
            let div = l[0][0] + l[1][1] + l[2][2];
            let c = (self.gamma * self.p[el] / self.rho[el]).sqrt();
            // β = 0.75 on the quadratic term (spec/fluid.md "Stable time step", C81).
            let q =
                if div < 0.0 { self.cl * c - 0.75 * self.cq * self.cq * self.length(&l) * div } else { self.cl * c };
            for d in 0..3 {
                let vmax = nodes.iter().map(|&k| self.v[k][d].abs()).fold(0.0, f64::max);
                dt = dt.min(self.h[d] / (q + (q * q + c * c).sqrt() + vmax));
            }
        }
        dt
    }

    /// Lagrangian phase 1–2: forces from the state at n, v* = vⁿ + Δt F/m, the boundary conditions.
    pub fn forces_and_velocities(&mut self, dt: f64) {
        let nn = self.v.len();
        let mut force = vec![[0.0; 3]; nn];
        self.update_mass();
        for el in 0..self.num_elements() {
            let nodes = self.en[el];
            let l = self.gradient(&nodes, &self.v);
            let div = l[0][0] + l[1][1] + l[2][2];
            let (rho, c) = (self.rho[el], (self.gamma * self.p[el] / self.rho[el]).sqrt());
            let len = self.length(&l);
            let q = if div < 0.0 { rho * len * (self.cq * self.cq * len * div * div - self.cl * c * div) } else { 0.0 };
            let m = rho * self.vol;
            let dv_half = 0.5 * dt * self.vol * div;
            let e_half = self.e[el] - (self.p[el] + q) * dv_half / m;
            self.p_half[el] = (self.gamma - 1.0) * (m / (self.vol + dv_half)) * e_half;
            self.q[el] = q;
            let pq = self.p_half[el] + q;
            let ah = 0.25 * self.qhg * self.vol.powf(2.0 / 3.0) * rho * c;
            self.ah[el] = ah;
            let hs = Self::hourglass_sums(&nodes, &self.v);
            for (a, &node) in nodes.iter().enumerate() {
                let s = S[a];
                let gam = [s[1] * s[2], s[0] * s[2], s[0] * s[1], s[0] * s[1] * s[2]];
                for cc in 0..3 {
                    let mut f = pq * self.area[cc] / 4.0 * s[cc];
                    for al in 0..4 {
                        f -= ah * hs[al][cc] * gam[al];
                    }
                    force[node][cc] += f;
                }
            }
        }
        for &(node, f) in &self.outflow_force {
            for c in 0..3 {
                force[node][c] += f[c];
            }
        }
        self.v0 = self.v.clone();
        for k in 0..nn {
            for c in 0..3 {
                self.v[k][c] += dt * force[k][c] / self.mass[k];
            }
        }
        self.apply_bcs(false);
    }

    /// Lagrangian phase 3–4 and the remap (sweeps, walls, the return of C30, ambient, EOS).
    pub fn finish(&mut self, dt: f64) {
        self.apply_bcs(false);
        let nn = self.v.len();
        let vbar: Vec<[f64; 3]> = (0..nn).map(|k| [0, 1, 2].map(|c| 0.5 * (self.v0[k][c] + self.v[k][c]))).collect();
        // Swept volumes of every face of every axis, indexed by the face's (i, j, k) with n_d + 1 along d.
        let mut vf: [Vec<f64>; 3] = [vec![], vec![], vec![]];
        for d in 0..3 {
            let mut nf = self.n;
            nf[d] += 1;
            vf[d] = vec![0.0; nf[0] * nf[1] * nf[2]];
            for k in 0..nf[2] {
                for j in 0..nf[1] {
                    for i in 0..nf[0] {
                        let mut sum = 0.0;
                        for (a, b) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            let mut ijk = [i, j, k];
                            ijk[(d + 1) % 3] += a;
                            ijk[(d + 2) % 3] += b;
                            sum += vbar[self.node(ijk[0], ijk[1], ijk[2])][d];
                        }
                        vf[d][i + nf[0] * (j + nf[1] * k)] = 0.25 * dt * self.area[d] * sum;
                    }
                }
            }
        }
        let face = |d: usize, ijk: [usize; 3], n: [usize; 3]| {
            let mut nf = n;
            nf[d] += 1;
            ijk[0] + nf[0] * (ijk[1] + nf[1] * ijk[2])
        };
        let n = self.n;
        let net = |el_ijk: [usize; 3], d: usize, vf: &[Vec<f64>; 3]| {
            let mut hi = el_ijk;
            hi[d] += 1;
            vf[d][face(d, hi, n)] - vf[d][face(d, el_ijk, n)]
        };
        for el in 0..self.num_elements() {
            let ijk = self.ijk(el);
            let nodes = self.element_nodes(ijk);
            let dnet = net(ijk, 0, &vf) + net(ijk, 1, &vf) + net(ijk, 2, &vf);
            let mut work = -(self.p_half[el] + self.q[el]) * dnet;
            let (h0, h1) = (Self::hourglass_sums(&nodes, &self.v0), Self::hourglass_sums(&nodes, &vbar));
            let mut wh = 0.0;
            for al in 0..4 {
                for c in 0..3 {
                    wh += (self.ah[el] * h0[al][c]) * h1[al][c];
                }
            }
            work += dt * wh;
            let m = self.rho[el] * self.vol;
            self.e[el] += work / m;
            self.rho[el] = m / (self.vol + dnet);
        }
        // The sweeps.
        let order = if self.steps % 2 == 0 { [0, 1, 2] } else { [2, 1, 0] };
        for s in 0..3 {
            let d = order[s];
            let remaining = &order[s..];
            let ne = self.num_elements();
            let (mut pre, mut post) = (vec![0.0; ne], vec![0.0; ne]);
            for el in 0..ne {
                let ijk = self.ijk(el);
                let mut p = self.vol;
                for &a in remaining {
                    p += net(ijk, a, &vf);
                }
                pre[el] = p;
                post[el] = p - net(ijk, d, &vf);
            }
            let mf = self.sweep_cells(d, &vf[d], &pre, &post);
            self.sweep_momentum(d, &mf);
        }
        self.apply_bcs(true);
        self.return_ke();
        self.apply_ambient();
        self.eos();
        self.update_mass();
        self.steps += 1;
    }

    /// Mass and energy along d; returns the face mass fluxes (face indexing as the volume fluxes)
    /// and the post-sweep element masses, which the momentum sweep's dual masses are built from.
    fn sweep_cells(&mut self, d: usize, vf: &[f64], pre: &[f64], post: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.n;
        let len = n[d];
        let mut nf = n;
        nf[d] += 1;
        let mut mf = vec![0.0; nf[0] * nf[1] * nf[2]];
        let mut post_mass = vec![0.0; self.num_elements()];
        let (d1, d2) = ((d + 1) % 3, (d + 2) % 3);
        for t2 in 0..n[d2] {
            for t1 in 0..n[d1] {
                let at = |a: usize| {
                    let mut ijk = [0; 3];
                    (ijk[d], ijk[d1], ijk[d2]) = (a, t1, t2);
                    ijk
                };
                let els: Vec<usize> = (0..len).map(|a| self.elem(at(a))).collect();
                let faces: Vec<usize> = (0..=len)
                    .map(|a| {
                        let ijk = at(a);
                        ijk[0] + nf[0] * (ijk[1] + nf[1] * ijk[2])
                    })
                    .collect();
                // Buffers with two ghosts each side (cell a ↔ buffer a + 2).
                let mut r = vec![0.0; len + 4];
                let mut e = vec![0.0; len + 4];
                let mut pr = vec![0.0; len + 4];
                for a in 0..len {
                    (r[a + 2], e[a + 2], pr[a + 2]) = (self.rho[els[a]], self.e[els[a]], pre[els[a]]);
                }
                let ghost = |bc: Bc, r: f64, e: f64| match bc {
                    Bc::Inflow(_, rho, en) => (rho, en),
                    _ => (r, e),
                };
                let (rl, el) = ghost(self.bc[2 * d], r[2], e[2]);
                let (rh, eh) = ghost(self.bc[2 * d + 1], r[len + 1], e[len + 1]);
                for b in [0, 1] {
                    (r[b], e[b], pr[b]) = (rl, el, pr[2]);
                }
                for b in [len + 2, len + 3] {
                    (r[b], e[b], pr[b]) = (rh, eh, pr[len + 1]);
                }
                let mut sr = vec![0.0; len + 4];
                let mut se = vec![0.0; len + 4];
                for b in 1..len + 3 {
                    sr[b] = mc(r[b] - r[b - 1], r[b + 1] - r[b]);
                    se[b] = mc(e[b] - e[b - 1], e[b + 1] - e[b]);
                }
                let (mut fm, mut fe) = (vec![0.0; len + 1], vec![0.0; len + 1]);
                for a in 0..=len {
                    let v = vf[faces[a]];
                    let (dn, sgn) = if v > 0.0 { (a + 1, 0.5) } else { (a + 2, -0.5) };
                    let sigma = v.abs() / pr[dn];
                    let m = v * (r[dn] + sgn * (1.0 - sigma) * sr[dn]);
                    let sigma_m = m.abs() / (r[dn] * pr[dn]);
                    fm[a] = m;
                    fe[a] = m * (e[dn] + sgn * (1.0 - sigma_m) * se[dn]);
                    mf[faces[a]] = m;
                }
                for a in 0..len {
                    let m_pre = r[a + 2] * pr[a + 2];
                    let m_post = m_pre + fm[a] - fm[a + 1];
                    self.e[els[a]] = (e[a + 2] * m_pre + fe[a] - fe[a + 1]) / m_post;
                    self.rho[els[a]] = m_post / post[els[a]];
                    post_mass[els[a]] = m_post;
                }
            }
        }
        (mf, post_mass)
    }

    fn sweep_momentum(&mut self, d: usize, (mf, post_mass): &(Vec<f64>, Vec<f64>)) {
        let n = self.n;
        let len = n[d];
        let nl = len + 1;
        let mut nfc = n;
        nfc[d] += 1;
        let (d1, d2) = ((d + 1) % 3, (d + 2) % 3);
        // Elements along an axis beside node plane t: t − 1 and t where they exist.
        let adjacent = |axis: usize, t: usize| -> Vec<usize> {
            let mut out = Vec::new();
            if t > 0 {
                out.push(t - 1);
            }
            if t < n[axis] {
                out.push(t);
            }
            out
        };
        for t2 in 0..=n[d2] {
            for t1 in 0..=n[d1] {
                let (a1, a2) = (adjacent(d1, t1), adjacent(d2, t2));
                let mut s = vec![0.0; len + 1];
                let mut t = vec![0.0; len];
                for &e1 in &a1 {
                    for &e2 in &a2 {
                        for a in 0..=len {
                            let mut ijk = [0; 3];
                            (ijk[d], ijk[d1], ijk[d2]) = (a, e1, e2);
                            s[a] += mf[ijk[0] + nfc[0] * (ijk[1] + nfc[1] * ijk[2])];
                            if a < len {
                                t[a] += post_mass[self.elem(ijk)];
                            }
                        }
                    }
                }
                let nodes: Vec<usize> = (0..nl)
                    .map(|a| {
                        let mut ijk = [0; 3];
                        (ijk[d], ijk[d1], ijk[d2]) = (a, t1, t2);
                        self.node(ijk[0], ijk[1], ijk[2])
                    })
                    .collect();
                let mut flux = vec![0.0; nl + 1];
                flux[0] = 0.25 * s[0];
                for a in 1..=len {
                    flux[a] = 0.125 * (s[a - 1] + s[a]);
                }
                flux[len + 1] = 0.25 * s[len];
                let mut mpost = vec![0.0; nl];
                mpost[0] = 0.125 * t[0];
                for a in 1..len {
                    mpost[a] = 0.125 * (t[a - 1] + t[a]);
                }
                mpost[len] = 0.125 * t[len - 1];
                let mut mpre = vec![0.0; nl + 4];
                let mut vel = vec![[0.0; 3]; nl + 4];
                for a in 0..nl {
                    mpre[a + 2] = mpost[a] - flux[a] + flux[a + 1];
                    vel[a + 2] = self.v[nodes[a]];
                }
                for b in [0, 1] {
                    mpre[b] = mpre[2];
                    vel[b] = vel[2];
                }
                for b in [nl + 2, nl + 3] {
                    mpre[b] = mpre[nl + 1];
                    vel[b] = vel[nl + 1];
                }
                let mut sv = vec![[0.0; 3]; nl + 4];
                for b in 1..nl + 3 {
                    for c in 0..3 {
                        sv[b][c] = mc(vel[b][c] - vel[b - 1][c], vel[b + 1][c] - vel[b][c]);
                    }
                }
                let mut mom = vec![[0.0; 3]; nl + 1];
                let mut kef = vec![0.0; nl + 1];
                for a in 0..=nl {
                    let flow = flux[a];
                    let (dn, sgn) = if flow > 0.0 { (a + 1, 0.5) } else { (a + 2, -0.5) };
                    let half = sgn * (1.0 - flow.abs() / mpre[dn]);
                    let mut ke = 0.0;
                    for c in 0..3 {
                        let vfc = vel[dn][c] + half * sv[dn][c];
                        mom[a][c] = flow * vfc;
                        ke += vfc * vfc;
                    }
                    kef[a] = 0.5 * flow * ke;
                }
                for a in 0..nl {
                    let (mp, mq) = (mpre[a + 2], mpost[a]);
                    let mut dk = 0.0;
                    let mut vnew = [0.0; 3];
                    for c in 0..3 {
                        let vo = vel[a + 2][c];
                        vnew[c] = (vo * mp + mom[a][c] - mom[a + 1][c]) / mq;
                        dk += mp * vo * vo - mq * vnew[c] * vnew[c];
                    }
                    self.v[nodes[a]] = vnew;
                    self.mass[nodes[a]] = mq;
                    self.dke[nodes[a]] += 0.5 * dk + kef[a] - kef[a + 1];
                }
            }
        }
    }

    fn return_ke(&mut self) {
        let nn = self.v.len();
        let mut u = vec![0.0; nn];
        for el in 0..self.num_elements() {
            let ue = 0.125 * self.vol * self.rho[el] * self.e[el];
            for node in self.en[el] {
                u[node] += ue;
            }
        }
        let (mut gain, mut frac) = (vec![0.0; nn], vec![0.0; nn]);
        for k in 0..nn {
            let d = self.dke[k];
            if d >= 0.0 {
                gain[k] = d / self.mass[k];
                self.dke[k] = 0.0;
            } else {
                let take = if u[k] > 0.0 { d.max(-0.5 * u[k]) } else { 0.0 };
                frac[k] = if u[k] > 0.0 { take / u[k] } else { 0.0 };
                self.dke[k] = d - take;
            }
        }
        for el in 0..self.num_elements() {
            let (mut g, mut f) = (0.0, 0.0);
            for node in self.en[el] {
                g += gain[node];
                f += frac[node];
            }
            self.e[el] = self.e[el] * (1.0 + 0.125 * f) + 0.125 * g;
        }
    }

    /// mass, momentum, internal (with the held-back deficits), kinetic.
    pub fn totals(&self) -> (f64, [f64; 3], f64, f64) {
        let mut m_node = vec![0.0; self.v.len()];
        let (mut mass, mut ei) = (0.0, self.dke.iter().sum::<f64>());
        for el in 0..self.num_elements() {
            mass += self.rho[el] * self.vol;
            ei += self.rho[el] * self.vol * self.e[el];
            for node in self.en[el] {
                m_node[node] += 0.125 * self.vol * self.rho[el];
            }
        }
        let (mut mom, mut ek) = ([0.0; 3], 0.0);
        for (k, m) in m_node.iter().enumerate() {
            let mut v2 = 0.0;
            for c in 0..3 {
                mom[c] += m * self.v[k][c];
                v2 += self.v[k][c] * self.v[k][c];
            }
            ek += 0.5 * m * v2;
        }
        (mass, mom, ei, ek)
    }

    /// The element holding x and its trilinear node weights (None outside).
    pub fn master(&self, x: [f64; 3]) -> Option<(usize, [usize; 8], [f64; 8])> {
        let mut ijk = [0; 3];
        let mut xi = [0.0; 3];
        for d in 0..3 {
            let s = x[d] / self.h[d];
            if !(s >= 0.0 && s <= self.n[d] as f64) {
                return None;
            }
            let i = (s.floor() as usize).min(self.n[d] - 1);
            ijk[d] = i;
            xi[d] = 2.0 * (s - i as f64) - 1.0;
        }
        let w = S.map(|s| 0.125 * (1.0 + s[0] * xi[0]) * (1.0 + s[1] * xi[1]) * (1.0 + s[2] * xi[2]));
        Some((self.elem(ijk), self.element_nodes(ijk), w))
    }
}
