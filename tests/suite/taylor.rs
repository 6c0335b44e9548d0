//! Taylor bars on a rigid frictionless wall (RZ) and the wall itself.

use super::common;
use coldspray::sph::Simulation;
use coldspray::sph::diagnostics;
use coldspray::sph::material::Strength;
use coldspray::sph::plan::{self, BodyPlan, Plan};
use coldspray::sph::tensor::Vec2;
use coldspray::study::observables::{self, Bar};

/// A bar run to its end: the bar measures at the end, how much the length and the plastic work
/// changed over the last tenth of the run (fractions of the length and of the total plastic
/// work), and the energy error over the initial kinetic energy.
struct BarRun {
    bar: Bar,
    length_change: f64,
    plastic_work_change: f64,
    energy_error: f64,
}

fn run_bar(plan: Plan) -> BarRun {
    let end = plan.time.end_time_s;
    let mut sim = Simulation::new(plan);
    let e0 = diagnostics::energy(&sim);
    let mut at_nine_tenths = None;
    while !sim.finished() {
        sim.step().unwrap_or_else(|e| panic!("run failed: {e}"));
        if at_nine_tenths.is_none() && sim.time_s >= 0.9 * end {
            at_nine_tenths = Some((observables::bar(&sim).expect("a bar"), diagnostics::energy(&sim)));
        }
    }
    let (before, e_before) = at_nine_tenths.expect("the run reaches 90 % of its end");
    let e = diagnostics::energy(&sim);
    let bar = observables::bar(&sim).expect("a bar");
    BarRun {
        bar,
        length_change: (bar.length_m - before.length_m).abs() / bar.length_m,
        plastic_work_change: (e.plastic_work_j_per_m - e_before.plastic_work_j_per_m) / e.plastic_work_j_per_m,
        energy_error: (e.total_j_per_m - e0.total_j_per_m).abs() / e0.kinetic_j_per_m,
    }
}

/// The bar has stopped deforming: the plastic work grows by less than 0.1 % over the last tenth of
/// the run, and the length changes by less than the elastic vibration a free bar keeps after it
/// leaves the wall (amplitude ≈ Y/E of the length: 0.4 % for 42CrMo4, 0.2 % for copper).
fn assert_stopped(run: &BarRun, elastic_strain: f64) {
    assert!(
        run.plastic_work_change < 1e-3,
        "still deforming: plastic work +{:.2e} over the last tenth",
        run.plastic_work_change
    );
    assert!(run.length_change < elastic_strain, "length change {:.2e} over the last tenth", run.length_change);
}

fn reference(code: &str, field: &str) -> f64 {
    let text = std::fs::read_to_string(common::root("reference-data/taylor_42crmo4.toml")).unwrap();
    let t: toml::Table = toml::from_str(&text).unwrap();
    t["results"][code][field]["value"].as_float().unwrap_or_else(|| panic!("{code}.{field}"))
}

/// The bar's final length and impact-face diameter each within the given fraction of both
/// references (reference-data/taylor_42crmo4.toml).
fn assert_on_references(bar: &Bar, length_tolerance: f64, face_tolerance: f64) {
    for code in ["dynela", "abaqus"] {
        let (l, d) = (reference(code, "final_length_m"), reference(code, "impact_face_diameter_m"));
        assert!(
            (bar.length_m - l).abs() / l < length_tolerance,
            "{code}: final length {:.3} mm against {:.2} mm",
            bar.length_m * 1e3,
            l * 1e3
        );
        assert!(
            (bar.impact_face_diameter_m - d).abs() / d < face_tolerance,
            "{code}: impact face {:.3} mm against {:.2} mm",
            bar.impact_face_diameter_m * 1e3,
            d * 1e3
        );
    }
}

/// The DynELA/Abaqus axisymmetric Johnson–Cook bar (reference-data/taylor_42crmo4.toml) at the
/// study's 32 cells across. Resolution ladder (this code, 16/32/48/64 cells, final length;
/// impact-face diameter): 27.08/26.80/26.69/26.64 mm; 9.51/10.29/10.62/10.83 mm, against
/// 26.52–26.56 and 11.15–11.16 mm. The tolerance at 32 cells is twice the change from 32 to 64
/// cells (0.16 mm, 0.6 %, for the length; 0.54 mm, 5 %, for the face) plus the spread of the
/// two references: 1.5 % and 10.5 %. The face-centre plastic strain and temperature are not
/// compared: the particles of the impact face next to the axis do not converge (see the study's
/// page), while the length and the face do.
#[test]
fn the_42crmo4_bar_matches_abaqus_and_dynela_in_length_and_impact_face() {
    let plan = common::plan("studies/taylor-42crmo4-rz.toml", &[]);
    let run = run_bar(plan);
    let bar = run.bar;
    assert_on_references(&bar, 0.015, 0.105);
    // Y/E with Y = A = 806 MPa, E = 206 GPa.
    assert_stopped(&run, 806e6 / 206e9);
    assert!(run.energy_error < 0.01, "energy error {:.2e} of the initial kinetic energy", run.energy_error);
}

/// The same bar with Balsara's switch on the artificial viscosity, which keeps it out of the
/// shear of the mushrooming foot (the trap of bulk viscosity stiffening a Johnson–Cook bar,
/// physics-facts §4). Ladder (this code, 16/32/48/64 cells; final length; impact-face diameter):
/// 26.670/26.573/26.538/26.518 mm; 10.339/10.965/11.223/11.330 mm, against 26.52–26.56 and
/// 11.15–11.16 mm; without the switch 27.076/26.792/26.690/26.637 and 9.510/10.284/10.619/10.838
/// mm (the test above). The switch takes the viscous share of the impact energy from 10.1 % to
/// 3.3 % at 32 cells. Tolerances at 32 cells, set as above (twice the change from 32 to 64 cells
/// plus the references' spread): 0.6 % for the length (2 × 0.21 % + 0.15 %) and 7 % for the face
/// (2 × 3.3 % + 0.1 %), against the 1.5 % and 10.5 % the bar needs without it.
#[test]
fn with_balsaras_switch_the_42crmo4_bar_is_closer_to_abaqus_and_dynela() {
    let plan = common::plan("studies/taylor-42crmo4-rz.toml", &["artificial_viscosity.balsara=true"]);
    assert!(plan.artificial_viscosity.is_some_and(|a| a.balsara));
    let run = run_bar(plan);
    let bar = run.bar;
    assert_on_references(&bar, 0.006, 0.07);
    assert_stopped(&run, 806e6 / 206e9);
    assert!(run.energy_error < 0.01, "energy error {:.2e} of the initial kinetic energy", run.energy_error);
}

/// The copper bar (Johnson & Cook 1983 constants) has stopped deforming by the end of its study.
#[test]
fn the_copper_bar_has_stopped_by_the_end_of_its_study() {
    let plan = common::plan("studies/taylor-cu-rz.toml", &[]);
    let run = run_bar(plan);
    // The flow stress of the worked bar (A + B ε^n at ε ≈ 1: 382 MPa) over E ≈ 2.6 G (120 GPa).
    assert_stopped(&run, 382e6 / 120e9);
    assert!(run.bar.length_m < 0.9 * run.bar.initial_length_m, "the bar hardly deformed: {:.4} m", run.bar.length_m);
    assert!(run.energy_error < 0.01, "energy error {:.2e}", run.energy_error);
}

/// An elastic block strikes the frictionless wall obliquely (plane strain): the wall pushes only
/// along its normal, so the tangential momentum stays what it was to round-off, and the energy
/// budget (kinetic + internal + stored wall energy) closes.
#[test]
fn the_wall_is_frictionless_and_conservative() {
    let dp = 1e-4;
    let mut m = common::material("steel_42crmo4", true);
    m.strength = Strength::Elastic { shear_modulus_pa: m.shear_modulus() };
    let lattice = coldspray::scene::geometry::rectangle(Vec2::new(0.0, 0.0), 8, 8, dp, 0);
    let v0 = Vec2::new(30.0, -30.0);
    let body = BodyPlan::new("particle", m, dp, lattice, v0, 293.0);
    let mut plan = common::single_body_plan("block-on-wall", plan::Geometry::PlaneStrain, body, 1.3 * dp, 2e-7);
    plan.wall = Some(plan::RigidWall { surface_y_m: 0.0 });
    let mut sim = Simulation::new(plan);
    let p0 = diagnostics::momentum(&sim);
    let e0 = diagnostics::energy(&sim);
    let mut pressed = false;
    while !sim.finished() {
        sim.step().unwrap_or_else(|e| panic!("run failed: {e}"));
        pressed |= sim.contact_stored_energy() > 0.0;
    }
    assert!(pressed, "the block never reached the wall");
    let p = diagnostics::momentum(&sim);
    assert!((p.x - p0.x).abs() <= 1e-12 * p0.x.abs(), "tangential momentum {:.15e} → {:.15e}", p0.x, p.x);
    assert!(p.y > 0.0, "the block should move away from the wall by the end (p_y = {:.3e})", p.y);
    let e = diagnostics::energy(&sim);
    let error = (e.total_j_per_m - e0.total_j_per_m).abs() / e0.kinetic_j_per_m;
    assert!(error < 1e-3, "energy error {error:.2e} of the initial kinetic energy");
}

/// A scene has a substrate or a wall, not both; a wall scene takes no cohesive zone and no
/// substrate values; its bar can change material, size and speed from the command line.
#[test]
fn wall_scenes_refuse_what_they_do_not_have() {
    let data = coldspray::scene::materials::default_data_dir();
    let path = common::root("studies/taylor-42crmo4-rz.toml");
    let load = |o: &[&str]| {
        let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
        coldspray::scene::load_plan(&path, &o, &data).map(|(_, p)| p)
    };
    let both = load(&["substrate.material=ss304"]).unwrap_err().to_string();
    assert!(both.contains("wall") && both.contains("not both"), "{both}");
    let bonds = load(&["contact.cohesive_zone.sigma0_pa=1e7", "contact.cohesive_zone.delta_c_m=1e-8"]);
    assert!(bonds.unwrap_err().to_string().contains("contact.cohesive_zone"));
    let mut scene = coldspray::scene::load(&path, &[]).unwrap();
    let refused = coldspray::scene::params::set(&mut scene, "substrate.width_diameters", 4.0).unwrap_err();
    assert!(refused.contains("[wall]"), "{refused}");
    let plan = load(&[
        "particle.material=cu_ofhc",
        "particle.length_m=25.6e-3",
        "particle.diameter_m=6.4e-3",
        "particle.velocity_m_per_s=190",
    ])
    .unwrap();
    let bar = &plan.bodies[0];
    assert_eq!(bar.material.name, "cu_ofhc");
    assert_eq!(bar.velocity_m_per_s, [0.0, -190.0]);
    assert!((bar.bar_length_m.unwrap() - 25.6e-3).abs() < 1e-12);
    assert_eq!(plan.bodies.len(), 1);
    assert!(plan.contact.is_none() && plan.wall.is_some());
    assert!(plan.passes().contains(&"wall"));
}
