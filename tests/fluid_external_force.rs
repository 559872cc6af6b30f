//! External nodal forces (the f of Eq 8, as the coupling's Eq 21 applies them): a force F added
//! with `add_nodal_force` before a step changes the total momentum of a periodic box by exactly
//! F Δt (the remap conserves momentum), acts for one step only (the buffer is cleared), and the
//! split methods driven one by one give the same result as `step`.

use porous_fsi::fluid::{shape_functions, BoundariesSpec, BoundarySpec, Fluid, FluidSpec, GridSpec, StateSpec};

fn periodic_box() -> Fluid {
    let grid = GridSpec { origin: [0.0; 3], lengths: [1.0, 0.8, 0.6], nx: 5, ny: 4, nz: 3 };
    let mut spec = FluidSpec::uniform(grid, StateSpec::new(1.2, 1.0e5, [3.0, -1.0, 0.5]));
    spec.boundaries = BoundariesSpec::all(BoundarySpec::Periodic);
    Fluid::new(&spec).unwrap()
}

#[test]
fn nodal_force_changes_momentum_by_f_dt() {
    let mut f = periodic_box();
    let p0 = f.totals().momentum;
    let dt = 0.5 * f.stable_dt().dt;
    // Spread F over the nodes of the element holding a point, with the shape functions (Eq 21).
    let force = [2.0, -3.0, 0.7];
    let (el, xi) = f.locate([0.37, 0.41, 0.29]).unwrap();
    let nodes = f.element_nodes(el);
    for (&n, w) in nodes.iter().zip(shape_functions(xi)) {
        f.add_nodal_force(n, force.map(|c| w * c));
    }
    f.step(dt);
    let p1 = f.totals().momentum;
    let scale = f.totals().mass * 3.0;
    for c in 0..3 {
        let err = (p1[c] - p0[c] - force[c] * dt).abs() / scale;
        println!(
            "momentum[{c}]: change {:.6e}, F dt {:.6e}, error {err:.1e} (relative to Σm|v|)",
            p1[c] - p0[c],
            force[c] * dt
        );
        // Round-off of the momentum sums only.
        assert!(err < 1e-13);
    }
    // The buffer was cleared: the next step conserves momentum.
    f.step(dt);
    let p2 = f.totals().momentum;
    for c in 0..3 {
        assert!((p2[c] - p1[c]).abs() / scale < 1e-13);
    }
}

#[test]
fn split_methods_equal_step() {
    let mut a = periodic_box();
    let mut b = periodic_box();
    a.set_velocities_with(|x| [3.0 + (6.0 * x[1]).sin(), -1.0, 0.5 * (5.0 * x[0]).cos()]);
    b.set_velocities_with(|x| [3.0 + (6.0 * x[1]).sin(), -1.0, 0.5 * (5.0 * x[0]).cos()]);
    for _ in 0..5 {
        let dt = 0.5 * a.stable_dt().dt;
        a.add_nodal_force(7, [1.0, 2.0, 3.0]);
        a.step(dt);
        b.lagrange_forces(dt, None);
        b.add_nodal_force(7, [1.0, 2.0, 3.0]);
        b.lagrange_velocities(dt, None);
        b.lagrange_volumes(dt, None);
        b.advect();
        b.end_step(dt);
    }
    assert_eq!(a.time(), b.time());
    assert_eq!(a.density(), b.density());
    for c in 0..3 {
        assert_eq!(a.velocity(c), b.velocity(c));
    }
}
