//! The known weakness of the Belytschko–Lin–Tsay element, shown rather than hidden: it takes the
//! velocity strains in the flat projection of the element and drops the corners' out-of-plane
//! offsets ẑᵢ. The offsets of four corners from the plane ⟂ both diagonals are always the warp
//! pattern ẑ = δ(1, −1, 1, −1) = δh, which B is orthogonal to, so the strain rates of a rigid
//! rotation stay exact; but γ·h = 4, so a rotation about an in-plane axis drives the *hourglass*
//! rates γ·v̂x, γ·v̂y = 4δω: a rigidly turning warped element builds spurious hourglass stress,
//! first order in the warp (spec/shell.md).

use nalgebra::Vector3;
use porous_fsi::shell::blt::{rates, Frame};

/// Unit square with corners 1 and 3 lifted by +δ and 2 and 4 by −δ (the pure warp mode).
fn warped(delta: f64) -> [Vector3<f64>; 4] {
    [
        Vector3::new(0.0, 0.0, delta),
        Vector3::new(1.0, 0.0, -delta),
        Vector3::new(1.0, 1.0, delta),
        Vector3::new(0.0, 1.0, -delta),
    ]
}

/// Largest spurious rate from a unit rigid rotation rate about each global axis through the
/// centroid: (strain rates [s⁻¹], hourglass rates per unit element size [s⁻¹]).
fn spurious(delta: f64) -> (f64, f64) {
    let x = warped(delta);
    let f = Frame::new(&x);
    let c = (x[0] + x[1] + x[2] + x[3]) / 4.0;
    let (mut strain, mut hourglass) = (0.0_f64, 0.0_f64);
    for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
        let v = x.map(|p| axis.cross(&(p - c)));
        let r = rates(&f, &v, &[axis; 4]);
        strain = r.membrane.iter().chain(&r.shear).fold(strain, |a, b| a.max(b.abs()));
        // Membrane and transverse hourglass rates are velocities: divide by the side L = 1 m.
        hourglass = r.hourglass[..3].iter().fold(hourglass, |a, b| a.max(b.abs()));
    }
    (strain, hourglass)
}

#[test]
fn warped_element_rigid_rotation_error() {
    eprintln!("BLT warped element under a unit rigid rotation rate\n  warp z/L   strain rate   hourglass rate / L");
    let flat = spurious(0.0);
    // Round-off: exact for a flat element.
    assert!(flat.0 < 1e-15 && flat.1 < 1e-15, "a flat element is exact under rigid rotation: {flat:?}");
    let deltas = [0.001, 0.01, 0.05, 0.1];
    let errs: Vec<(f64, f64)> = deltas.iter().map(|&d| spurious(d)).collect();
    for (d, e) in deltas.iter().zip(&errs) {
        eprintln!("  {d:>8}   {:.3e}     {:.4e}", e.0, e.1);
        // Round-off: the strain rates stay exact at any warp (B ⟂ h).
        assert!(e.0 < 1e-14, "strain rate {:e} at warp {d}", e.0);
        // The hourglass rate is 4δω exactly, whatever the warp.
        assert!((e.1 / (4.0 * d) - 1.0).abs() < 1e-6, "hourglass rate {:e} at warp {d}", e.1);
    }
}
