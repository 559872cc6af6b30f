//! The paper's channel (section 4.2, Table 1; spec/cases.md): the closed channel passes the inflow's
//! mass through the bulged membrane, the paper's set-up (reservoir inlet layer) passes a fraction of
//! it; in both the steady force on the membrane is the Ergun law at our own permeability velocity,
//! and the steady-state detector ends the run with the fabric at rest.

use porous_fsi::run;
use porous_fsi::scene::Scene;
use std::path::Path;

const E: f64 = 1.016e-4;
const A: f64 = 1599174.0;
const B: f64 = 480514.0;

fn summary(path: &str) -> impl Fn(&str) -> f64 {
    let scene = Scene::load(Path::new(path)).unwrap();
    let out = run::run(&scene, None, false).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let s = out.summary;
    move |name: &str| s.column(name).unwrap_or_else(|| panic!("no column {name}"))[0]
}

/// Checks shared by both scenes: steady before 20 s, fabric at rest, Ergun at our v_perm.
fn steady_and_ergun(s: &dyn Fn(&str) -> f64) {
    assert_eq!(s("membrane_flow_steady_reached [-]"), 1.0);
    let t = s("membrane_flow_steady_time [s]");
    assert!(t < 20.0, "steady at {t}");
    // Issue 14's "at rest": the fabric's kinetic energy over the last quarter below 1e-6 of its peak
    // (the detector's own criterion with kinetic_energy = 1e-6, C99, checked here from the summary).
    let quarter = s("membrane_kinetic_energy_last_quarter_over_peak [-]");
    assert!(quarter < 1e-6, "kinetic energy over the last quarter {quarter:e} of its peak");
    let v = s("membrane_flow_permeability_velocity [m/s]");
    let law = E * (A * v + B * v * v);
    // Recomputed here from the constants (independent of the code's Ergun), must match the column to round-off.
    assert!((s("membrane_flow_ergun_at_permeability_velocity [Pa]") / law - 1.0).abs() < 1e-12);
    // Issue 14's acceptance: the steady force over the section is the law at our v_perm within 2 %.
    let f = s("membrane_flow_force_over_section [Pa]");
    assert!((f / law - 1.0).abs() < 0.02, "force {f} Pa against Ergun {law} Pa at {v} m/s");
}

#[test]
fn closed_channel_passes_the_inflow_through_the_bulged_membrane() {
    let s = summary("fixtures/scenes/channel_closed.toml");
    steady_and_ergun(&s);
    // Mass conservation: v_perm = v_in S / A_deformed (ρ equal to 1 % here: Δp/p ~ 1e-2);
    // the interpolated flux and the outflow's differ by the membrane cells' interpolation (observed 3 %).
    let v_mass = 4.0 * 100.0 / s("membrane_flow_area [m^2]");
    assert!((s("membrane_flow_permeability_velocity_mass [m/s]") / v_mass - 1.0).abs() < 0.01);
    assert!((s("membrane_flow_permeability_velocity [m/s]") / v_mass - 1.0).abs() < 0.05);
    // Mass in and out at steady state over the detector's last window, with what the fluid stores
    // (its mass still drifts by ~1e-4 of the inflow per second): issue 14's 1e-4 (observed 3.5e-5).
    let balance = s("membrane_flow_mass_balance_window [-]");
    assert!(balance.abs() < 1e-4, "(out - in + dM/dt) / in = {balance:e} over the last window");
    // The fluid's own pressure drop two cells each side against the law at the velocity the drag acted
    // on (the end-of-step Lagrangian one, C60, exact at steady state); 1 % for the steady
    // discretisation across the membrane's cells (observed 0.2 %). Against the law at the remapped
    // v_perm it is 1.4 % lower at this Δt (spec/cases.md, the Ergun gap's parts).
    let v = s("membrane_flow_permeability_velocity_drag [m/s]");
    let law = E * (A * v + B * v * v);
    assert!((s("membrane_flow_pressure_drop [Pa]") / law - 1.0).abs() < 0.01);
}

#[test]
fn reservoir_layer_passes_a_fraction_of_the_inflow() {
    let s = summary("fixtures/scenes/channel_paper.toml");
    steady_and_ergun(&s);
    // The paper's 27 % at 10 m/s: the reservoir takes up the rest. 15-35 % brackets the paper's
    // 14-27 % over Table 1 (a closed channel would give ~90 %).
    let frac = s("membrane_flow_permeability_velocity [m/s]") / 10.0;
    assert!(frac > 0.15 && frac < 0.35, "v_perm / v_in = {frac}");
    assert!(s("membrane_flow_mass_flux_out [kg/s]") < 0.5 * s("membrane_flow_mass_flux_in [kg/s]"));
}

/// The golden reduced channel (fixtures/golden/channel_reduced, run by tests/fixtures.rs through
/// `verify`) checked against what does not come from the run: the Ergun law from the paper's a, b,
/// e at its recorded v_perm, and the full channel's v_perm.
#[test]
fn golden_reduced_channel_agrees_with_ergun_and_the_full_channel() {
    let mut r = csv::Reader::from_path("fixtures/golden/channel_reduced/summary.csv").unwrap();
    let names: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let row: Vec<f64> = r.records().next().unwrap().unwrap().iter().map(|x| x.parse().unwrap()).collect();
    let s = |n: &str| row[names.iter().position(|c| c == n).unwrap()];
    let v = s("membrane_flow_permeability_velocity [m/s]");
    let law = E * (A * v + B * v * v);
    // The column is the law at the column's velocity to round-off.
    assert!((s("membrane_flow_ergun_at_permeability_velocity [Pa]") / law - 1.0).abs() < 1e-12);
    // Issue 14's 2 % between the force over the section and the law at our own velocity.
    assert!((s("membrane_flow_force_over_section [Pa]") / law - 1.0).abs() < 0.02);
    // The full 30 m channel gives 2.853 m/s when steady at 2.2 s (spec/cases.md, the same Δt):
    // the reduction (10 m, 2 s) moves it by less than 5 %, the transient's own size at 1 s
    // (2.89 m/s in the full channel).
    assert!((v / 2.853 - 1.0).abs() < 0.05, "v_perm {v}");
    // The reservoir passes a fraction: the paper's 27 % at 10 m/s, 15-35 % as above.
    assert!(v / 10.0 > 0.15 && v / 10.0 < 0.35);
}

/// `reproduce table1`'s three ways (C116) build the scenes they say, from channel_paper.toml: the
/// inflow in both places, the drag update, and for the paper's way its fixed 55 µs with the check off.
#[test]
fn table1_ways_build_their_scenes() {
    use porous_fsi::reproduce::table1::{scene_for, Way, PAPER_DT};
    use porous_fsi::scene::DragUpdate;
    for way in Way::ALL {
        let s = scene_for(30.0, way).unwrap();
        let c = &s.couplings[0];
        let explicit = way != Way::Implicit;
        assert_eq!(c.drag_update == DragUpdate::Explicit, explicit, "{way:?}");
        assert_eq!(s.run.dt, (way == Way::PaperDt).then_some(PAPER_DT), "{way:?}");
        assert_eq!(s.run.allow_unstable_dt, way == Way::PaperDt, "{way:?}");
        let f = s.fluid.as_ref().unwrap();
        assert_eq!(f.initial.velocity, [0.0, 0.0, 30.0], "{way:?}");
    }
    assert_eq!(Way::parse_list("all").unwrap(), Way::ALL.to_vec());
    assert_eq!(Way::parse_list("paper-dt,implicit,paper-dt").unwrap(), vec![Way::PaperDt, Way::Implicit]);
}
