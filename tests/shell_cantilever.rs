//! A cantilever strip under a tip load (Eq 14, 16, 17): the tip deflection of the BLT shell,
//! brought to rest by dynamic relaxation, converges to the beam solution P L³ / (3 E I) (plus the
//! Timoshenko shear term P L / (κ G A)). ν = 0, so plate and beam theory agree.
//!
//! ```text
//!  clamped |=================================| ↓ P (split over the two tip nodes)
//!          0                                 L = 1 m, width 0.1 m, h = 0.01 m
//! ```

use nalgebra::Vector3;
use porous_fsi::shell::{Material, Mesh, Shell, CLAMPED};

fn tip_deflection(nx: usize) -> (f64, f64) {
    let (l, b, h) = (1.0, 0.1, 0.01);
    let mat = Material { young: 1.0e7, poisson: 0.0, density: 1000.0, no_compression: false };
    let mut s = Shell::new(Mesh::rectangle(l, b, nx, 1), mat, h, 3, 0.05);
    for i in s.mesh.select(|x| x.x < 1e-12) {
        s.fixity[i] = CLAMPED;
    }
    let tip = s.mesh.select(|x| (x.x - l).abs() < 1e-12);
    let p = 1e-4; // N: tip deflection 4e-4 m, well inside linear response
    for &i in &tip {
        s.nodal_force[i] = Vector3::new(0.0, 0.0, -p / tip.len() as f64);
    }
    // First bending mode: ω₁ = 3.516 √(EI / (ρ b h L⁴)) ≈ 1.01 rad/s; damping near critical.
    s.damping = 2.0;
    let dt = 0.9 * s.stable_dt();
    let steps = (30.0 / dt) as usize;
    for _ in 0..steps {
        s.step(dt);
    }
    let w = -tip.iter().map(|&i| s.x[i].z).sum::<f64>() / tip.len() as f64;
    (w, s.energy.hourglass / s.energy.internal.max(1e-300))
}

#[test]
fn cantilever_tip_deflection_converges() {
    let (l, b, h, e, p): (f64, f64, f64, f64, f64) = (1.0, 0.1, 0.01, 1.0e7, 1e-4);
    let i = b * h * h * h / 12.0;
    let g = e / 2.0; // ν = 0
    let exact = p * l.powi(3) / (3.0 * e * i) + p * l / (5.0 / 6.0 * g * b * h);
    eprintln!("cantilever, beam solution {exact:.6e} m\n  elements   tip [m]        error     hourglass/internal");
    let mut errs = Vec::new();
    for nx in [4, 8, 16, 32] {
        let (w, hg) = tip_deflection(nx);
        let err = w / exact - 1.0;
        eprintln!("  {nx:>8}   {w:.6e}   {:+.3} %   {hg:.2e}", 100.0 * err);
        assert!(hg < 0.1, "hourglass energy {hg}");
        errs.push(err.abs());
    }
    // The issue's band on the fine mesh.
    assert!(errs[3] < 0.02, "{errs:?}");
    // One-point bending of the BLT element is second order in the element length: observed order
    // near 2, gated at 1.7 (the dynamic-relaxation residual is below 1e-5 of the deflection).
    for k in 1..errs.len() {
        let order = (errs[k - 1] / errs[k]).log2();
        eprintln!("  observed order {order:.3}");
        assert!(order > 1.7, "{errs:?}");
    }
}
