//! Hencky's clamped circular membrane under uniform pressure (large deflection, Eq 13–17): the
//! constant K of w₀ = K a (q a / (E h))^{1/3} from our own shooting solution against the
//! literature, then the BLT membrane against it.

use porous_fsi::shell::hencky::{hencky_constant, profile};

/// Our shooting solution of the Föppl membrane equations gives Hencky's constant for ν = 0.3,
/// K = 0.6535 (the value quoted in the issue, from the corrected Hencky series), to four digits.
#[test]
fn hencky_constant_for_nu_0_3() {
    let k = hencky_constant(0.3);
    eprintln!(
        "Hencky constant: nu = 0.3: K = {k:.6}; nu = 0.25: {:.6}; nu = 0.5: {:.6}",
        hencky_constant(0.25),
        hencky_constant(0.5)
    );
    // The literature value is printed to 4 digits.
    assert!((k - 0.6535).abs() < 1e-4, "K = {k}");
}

/// The profile is flat-topped and vanishes at the clamped edge.
#[test]
fn hencky_profile_shape() {
    let p = profile(0.3);
    assert_eq!(*p.w.last().unwrap(), 0.0);
    assert!(p.w.windows(2).all(|w| w[1] <= w[0]), "monotone from the centre");
}

use porous_fsi::shell::{Material, Mesh, Shell, PINNED};

/// Runs the paper's fabric (E = 0.4309 GPa, h = 0.1016 mm, ν = 0.3) as a clamped disc of radius
/// 0.5 m under 300 Pa to rest by dynamic relaxation; returns the centre deflection and the ratio of
/// hourglass to internal energy.
fn membrane(n: usize, m: usize) -> (f64, f64) {
    let a = 0.5;
    let mat = Material { young: 0.4309e9, poisson: 0.3, density: 533.77, no_compression: false };
    let mut s = Shell::new(Mesh::disc(a, n, m), mat, 1.016e-4, 1, 0.05);
    for i in s.mesh.select(|x| (x.norm() - a).abs() < 1e-9 * a) {
        s.fixity[i] = PINNED;
    }
    s.pressure = 300.0;
    s.damping = 100.0; // s⁻¹, near critical for the first mode of the loaded membrane (~25 Hz)
    let dt = 0.9 * s.stable_dt();
    let centre = s.mesh.select(|x| x.norm() < 1e-12)[0];
    let steps = (0.35 / dt) as usize; // about 8 periods of the first mode: at rest to 1e-12 J
    for _ in 0..steps {
        s.step(dt);
    }
    assert!(s.energy.kinetic < 1e-9, "not at rest: {:e} J", s.energy.kinetic);
    (s.x[centre].z, s.energy.hourglass / s.energy.internal)
}

/// The BLT membrane (one thickness point) converges to Hencky's centre deflection; on the 8 × 6
/// block mesh (256 elements) it is within 3 %, and hourglass energy stays below 10 % of internal.
#[test]
fn hencky_membrane() {
    let (a, q, eh) = (0.5, 300.0, 0.4309e9 * 1.016e-4);
    let w0 = hencky_constant(0.3) * a * (q * a / eh).powf(1.0 / 3.0);
    eprintln!("Hencky membrane, exact w0 = {w0:.6} m\n  elements   w_centre [m]   error    hourglass/internal");
    let mut errors = Vec::new();
    for (n, m) in [(4, 3), (8, 6), (12, 9)] {
        let (w, hg) = membrane(n, m);
        let err = w / w0 - 1.0;
        eprintln!("  {:>8}   {w:.6}      {:+.3} %   {:.2e}", n * n + 4 * n * m, 100.0 * err, hg);
        assert!(hg < 0.1, "hourglass energy {hg}");
        errors.push(err.abs());
    }
    // The band for Hencky's solution.
    assert!(errors[1] < 0.03, "{errors:?}");
    assert!(errors[2] < 0.03, "{errors:?}");
}
