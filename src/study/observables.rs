//! Observables of a particle–substrate impact, computed from a simulation state. Lengths are
//! measured on particle boundaries: the extent of a body's particles plus one lattice spacing.
//! Shape measures count only particles still attached to their body (its largest connected
//! piece, see [`attached`]), so that fragments torn off by jetting do not set the splat width. The layout is the scene's: body 0 is the
//! particle, body 1 the substrate.

use crate::sph::Simulation;
use crate::sph::diagnostics;
use crate::sph::tensor::Vec2;
use serde::Serialize;

/// Shape and motion of the impact at one instant.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Impact {
    /// Particle width over its initial diameter (flattening ratio).
    pub flattening_ratio: f64,
    /// Particle height over its initial diameter.
    pub height_ratio: f64,
    /// Particle centre-of-mass velocity (m/s).
    pub particle_velocity_m_per_s: [f64; 2],
    /// Particle centre-of-mass height above the initial substrate surface (m).
    pub particle_centre_y_m: f64,
    /// Largest downward displacement of the substrate's initial top surface (m).
    pub crater_depth_m: f64,
    /// Width of the crater: span in x of the contiguous run of initial top-surface particles,
    /// around the deepest one, pushed down by more than half a spacing (m); 0 without a crater.
    pub crater_width_m: f64,
    /// Interface length: particle-body particles in contact with the substrate, each counting
    /// its spacing (m).
    pub contact_length_m: f64,
}

pub use crate::scene::study::{PARTICLE, SUBSTRATE};

/// Whether each particle of `body` belongs to the body's largest connected piece, linking two
/// particles when they lie within the kernel support (2h). Jetting tears off small fragments;
/// they leave the piece and no longer count for shape or rebound measures.
pub fn attached(sim: &Simulation, body: usize) -> Vec<bool> {
    let p = &sim.particles;
    let range = p.bodies[body].range.clone();
    let list = &sim.neighbours.same;
    let support2 = sim.kernel.support().powi(2);
    let first = range.start;
    let mut parent: Vec<usize> = (0..range.len()).collect();
    fn root(parent: &mut [usize], mut a: usize) -> usize {
        while parent[a] != a {
            parent[a] = parent[parent[a]];
            a = parent[a];
        }
        a
    }
    for i in range.clone() {
        for k in list.range(i) {
            let j = list.j()[k] as usize;
            if j > i && (p.state.x[i] - p.state.x[j]).norm_squared() <= support2 {
                let (a, b) = (root(&mut parent, i - first), root(&mut parent, j - first));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
    let roots: Vec<usize> = (0..range.len()).map(|k| root(&mut parent, k)).collect();
    let mut size = vec![0usize; range.len()];
    for &r in &roots {
        size[r] += 1;
    }
    let biggest = (0..range.len()).max_by(|&a, &b| size[a].cmp(&size[b]).then(b.cmp(&a))).unwrap_or(0);
    let mut out = vec![false; p.len()];
    for (k, &r) in roots.iter().enumerate() {
        out[first + k] = r == biggest;
    }
    out
}

/// Extent (min, max corners, m) of the attached particles of `body` (see [`attached`]).
pub fn attached_extent(sim: &Simulation, body: usize) -> (Vec2, Vec2) {
    let keep = attached(sim, body);
    let p = &sim.particles;
    let mut lo = Vec2::repeat(f64::INFINITY);
    let mut hi = Vec2::repeat(f64::NEG_INFINITY);
    for i in p.bodies[body].range.clone().filter(|&i| keep[i]) {
        lo = lo.inf(&p.state.x[i]);
        hi = hi.sup(&p.state.x[i]);
    }
    (lo, hi)
}

/// Impact observables of the current state.
pub fn impact(sim: &Simulation) -> Impact {
    let bodies = &sim.particles.bodies;
    let particle = &bodies[PARTICLE];
    let d0 = sim.plan.diameter_m(PARTICLE);
    let rz = sim.plan.geometry == crate::sph::plan::Geometry::Axisymmetric;
    let (lo, hi) = attached_extent(sim, PARTICLE);
    let (centre, velocity) = diagnostics::body_centre(sim, PARTICLE);
    let (crater_depth_m, crater_width_m) = if bodies.len() > SUBSTRATE {
        let sub = &bodies[SUBSTRATE];
        let initial = &sim.plan.bodies[SUBSTRATE].lattice.positions;
        let top = initial.iter().map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
        let tol = 1e-3 * sub.spacing_m;
        // The top row, ordered by initial x, with each particle's downward displacement.
        let mut row: Vec<(f64, f64, f64)> = initial
            .iter()
            .enumerate()
            .filter(|(_, x0)| x0.y > top - tol)
            .map(|(k, x0)| {
                let x = sim.particles.state.x[sub.range.start + k];
                (x0.x, x.x, x0.y - x.y)
            })
            .collect();
        row.sort_by(|a, b| a.0.total_cmp(&b.0));
        let deepest = (0..row.len()).max_by(|&a, &b| row[a].2.total_cmp(&row[b].2).then(b.cmp(&a)));
        match deepest {
            Some(k) if row[k].2 > 0.5 * sub.spacing_m => {
                // The crater is the run of surface particles around the deepest one that are
                // pushed down by more than half a spacing (waves elsewhere do not count).
                let (mut lo, mut hi) = (k, k);
                while lo > 0 && row[lo - 1].2 > 0.5 * sub.spacing_m {
                    lo -= 1;
                }
                while hi + 1 < row.len() && row[hi + 1].2 > 0.5 * sub.spacing_m {
                    hi += 1;
                }
                // In RZ the row starts at the axis: the crater's diameter is twice its outer radius.
                let width =
                    if rz { 2.0 * (row[hi].1 + 0.5 * sub.spacing_m) } else { row[hi].1 - row[lo].1 + sub.spacing_m };
                (row[k].2, width)
            }
            Some(k) => (row[k].2.max(0.0), 0.0),
            None => (0.0, 0.0),
        }
    } else {
        (0.0, 0.0)
    };
    let contact_length_m = contact_length(sim);
    Impact {
        // In RZ the attached piece spans r = 0 … its outer radius: its diameter is twice that.
        flattening_ratio: if rz { 2.0 * (hi.x + 0.5 * particle.spacing_m) } else { hi.x - lo.x + particle.spacing_m }
            / d0,
        height_ratio: (hi.y - lo.y + particle.spacing_m) / d0,
        particle_velocity_m_per_s: [velocity.x, velocity.y],
        particle_centre_y_m: centre.y,
        crater_depth_m,
        crater_width_m,
        contact_length_m,
    }
}

/// The measures of a Taylor bar (a bar-shaped particle, `BodyPlan::bar_length_m`), as the
/// finite-element references report them: lengths on particle boundaries (extent plus one spacing),
/// the impact face followed as the particles that started in the bar's lowest row (the
/// analogue of the face's corner node of a mesh).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Bar {
    /// Initial length (m).
    pub initial_length_m: f64,
    /// Length now: the axial extent of the bar's attached particles (m).
    pub length_m: f64,
    /// Diameter of the impact face now (m): in RZ twice the outer radius of the initial lowest
    /// row, in plane strain its width.
    pub impact_face_diameter_m: f64,
    /// Largest equivalent plastic strain in the bar.
    pub max_plastic_strain: f64,
    /// Plastic strain of the particle of the initial lowest row nearest the axis (the element the
    /// references report).
    pub face_centre_plastic_strain: f64,
    /// Temperature of that particle (K; `None` without a temperature field).
    pub face_centre_temperature_k: Option<f64>,
}

/// The bar measures of the particle body, when it is a bar.
pub fn bar(sim: &Simulation) -> Option<Bar> {
    let plan = &sim.plan.bodies[PARTICLE];
    let initial_length_m = plan.bar_length_m?;
    let p = &sim.particles;
    let body = &p.bodies[PARTICLE];
    let dp = body.spacing_m;
    let (lo, hi) = attached_extent(sim, PARTICLE);
    let initial = &plan.lattice.positions;
    let bottom = initial.iter().map(|x| x.y).fold(f64::INFINITY, f64::min);
    let face: Vec<usize> =
        (0..initial.len()).filter(|&k| initial[k].y < bottom + 1e-3 * dp).map(|k| body.range.start + k).collect();
    let xs = face.iter().map(|&i| p.state.x[i].x);
    let (x_lo, x_hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    let impact_face_diameter_m = match sim.plan.geometry {
        crate::sph::plan::Geometry::Axisymmetric => 2.0 * (x_hi + 0.5 * dp),
        crate::sph::plan::Geometry::PlaneStrain => x_hi - x_lo + dp,
    };
    let centre = face
        .iter()
        .copied()
        .min_by(|&a, &b| initial[a - body.range.start].x.abs().total_cmp(&initial[b - body.range.start].x.abs()))?;
    let eps = p.state.eps_p.as_deref();
    Some(Bar {
        initial_length_m,
        length_m: hi.y - lo.y + dp,
        impact_face_diameter_m,
        max_plastic_strain: eps.map_or(0.0, |e| body.range.clone().map(|i| e[i]).fold(0.0, f64::max)),
        face_centre_plastic_strain: eps.map_or(0.0, |e| e[centre]),
        face_centre_temperature_k: p.state.temperature.as_ref().map(|t| t[centre]),
    })
}

/// Whether particle i of the particle body is now in contact with the substrate (a cross-body
/// pair within `CONTACT_RANGE` of its spacing).
fn in_contact(sim: &Simulation, i: usize) -> bool {
    use crate::sph::contact::{contact_distance, in_contact_range};
    let (p, list) = (&sim.particles, &sim.neighbours.cross);
    list.range(i).any(|k| {
        let j = list.j()[k] as usize;
        in_contact_range((p.state.x[i] - p.state.x[j]).norm(), contact_distance(sim, i, j))
    })
}

/// Σ over the particle body's particles that satisfy `keep` of their spacing √(m/ρ) times
/// `weight(i)` (1 for a length; 2π r_i for an area in RZ).
fn interface_sum(sim: &Simulation, keep: impl Fn(usize) -> bool, weight: impl Fn(usize) -> f64) -> f64 {
    sim.particles.bodies[PARTICLE]
        .range
        .clone()
        .filter(|&i| keep(i))
        .fold(0.0, |acc, i| acc + sim.spacing_of(i) * weight(i))
}

/// Length of the particle's surface now in contact with the substrate (m; in RZ the length in
/// the meridional plane, see [`interface_areas`]).
pub fn contact_length(sim: &Simulation) -> f64 {
    interface_sum(sim, |i| in_contact(sim, i), |_| 1.0)
}

/// Interface length held by active cohesive bonds, counted on the particle body (m): the
/// spacing √(m/ρ) of each bonded particle. Zero without a cohesive zone.
pub fn bonded_length(sim: &Simulation) -> f64 {
    match &sim.bonds {
        Some(b) => interface_sum(sim, |i| b.is_bonded(i), |_| 1.0),
        None => 0.0,
    }
}

/// In RZ, the particle's contact area and bonded area now (m²): each particle's spacing swept
/// round its ring, 2π r_i √(m_i/ρ_i); `None` in plane strain, where the interface is a length
/// per metre of depth.
pub fn interface_areas(sim: &Simulation) -> Option<(f64, f64)> {
    if sim.plan.geometry != crate::sph::plan::Geometry::Axisymmetric {
        return None;
    }
    let ring = |i: usize| 2.0 * std::f64::consts::PI * sim.particles.state.x[i].x;
    let contact = interface_sum(sim, |i| in_contact(sim, i), ring);
    let bonded = sim.bonds.as_ref().map_or(0.0, |b| interface_sum(sim, |i| b.is_bonded(i), ring));
    Some((contact, bonded))
}

/// The interface of the particles of the particle body that `keep` selects: (contact, bonded),
/// lengths in the meridional plane (m) in plane strain, areas swept round the axis (m²) in RZ. A
/// particle counts in the contact when it is in contact or holds an active bond (a bond can hold
/// a particle a little beyond the contact range).
pub fn interface_of(sim: &Simulation, keep: &[bool]) -> (f64, f64) {
    let rz = sim.plan.geometry == crate::sph::plan::Geometry::Axisymmetric;
    let weight = |i: usize| if rz { 2.0 * std::f64::consts::PI * sim.particles.state.x[i].x } else { 1.0 };
    let bonded = |i: usize| sim.bonds.as_ref().is_some_and(|b| b.is_bonded(i));
    let contact = interface_sum(sim, |i| keep[i] && (bonded(i) || in_contact(sim, i)), weight);
    (contact, interface_sum(sim, |i| keep[i] && bonded(i), weight))
}

/// What an observable is measured from: a simulation state with its impact measures, energy
/// budget and momentum, each computed once for every observable of the row.
pub struct State<'a> {
    pub sim: &'a Simulation,
    pub impact: Impact,
    pub energy: diagnostics::Energy,
    pub momentum: Vec2,
    /// The bar measures, when the particle is a bar.
    pub bar: Option<Bar>,
    /// The particle's elastic energy, (shear, compression) (see `diagnostics::elastic_energy`).
    pub elastic: (f64, f64),
}

impl<'a> State<'a> {
    /// The measures of `sim` now.
    pub fn of(sim: &'a Simulation) -> Self {
        State {
            sim,
            impact: impact(sim),
            energy: diagnostics::energy(sim),
            momentum: diagnostics::momentum(sim),
            bar: bar(sim),
            elastic: diagnostics::elastic_energy(sim, PARTICLE),
        }
    }

    /// Impact speed of the run (m/s, towards the substrate).
    fn speed(&self) -> f64 {
        -self.sim.plan.bodies[PARTICLE].velocity_m_per_s[1]
    }
}

/// One quantity of a simulation state, with its unit in its name: the one registry that the
/// time history (`history.csv`, every entry in order), the convergence ladders (by name) and the
/// calibration's state targets (by name) read. An observable added here reaches all three.
pub struct Observable {
    /// Name with its unit (`crater_depth_m`), or a ratio's name (`flattening_ratio`).
    pub name: &'static str,
    pub description: &'static str,
    pub measure: fn(&State) -> f64,
}

impl PartialEq for Observable {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl std::fmt::Debug for Observable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

/// Every observable, in the column order of `history.csv`.
pub static REGISTRY: &[Observable] = &[
    Observable { name: "time_s", description: "simulated time", measure: |s| s.sim.time_s },
    Observable { name: "step", description: "steps taken", measure: |s| s.sim.step as f64 },
    Observable { name: "dt_s", description: "last time step", measure: |s| s.sim.last_dt_s },
    Observable { name: "kinetic_energy_j_per_m", description: "kinetic energy", measure: |s| s.energy.kinetic_j_per_m },
    Observable {
        name: "internal_energy_j_per_m",
        description: "internal energy Σ m e",
        measure: |s| s.energy.internal_j_per_m,
    },
    Observable {
        name: "plastic_work_j_per_m",
        description: "cumulative plastic work",
        measure: |s| s.energy.plastic_work_j_per_m,
    },
    Observable {
        name: "viscous_dissipation_j_per_m",
        description: "cumulative artificial-viscosity dissipation",
        measure: |s| s.energy.viscous_dissipation_j_per_m,
    },
    Observable {
        name: "contact_energy_j_per_m",
        description: "energy stored in the contact penalty",
        measure: |s| s.energy.contact_j_per_m,
    },
    Observable {
        name: "adhesion_work_j_per_m",
        description: "work done against the cohesive zone",
        measure: |s| s.energy.adhesion_work_j_per_m,
    },
    Observable { name: "total_energy_j_per_m", description: "total energy", measure: |s| s.energy.total_j_per_m },
    Observable { name: "momentum_x_kg_m_per_s", description: "total momentum, x", measure: |s| s.momentum.x },
    Observable { name: "momentum_y_kg_m_per_s", description: "total momentum, y", measure: |s| s.momentum.y },
    Observable {
        name: "max_temperature_k",
        description: "highest temperature (NaN without a temperature field)",
        measure: |s| diagnostics::max_temperature(s.sim).unwrap_or(f64::NAN),
    },
    Observable {
        name: "max_plastic_strain",
        description: "largest equivalent plastic strain",
        measure: |s| diagnostics::max_plastic_strain(s.sim),
    },
    Observable {
        name: "bar_length_m",
        description: "a bar's length (NaN unless the particle is a bar)",
        measure: |s| s.bar.map_or(f64::NAN, |b| b.length_m),
    },
    Observable {
        name: "impact_face_diameter_m",
        description: "diameter of a bar's impact face (NaN unless the particle is a bar)",
        measure: |s| s.bar.map_or(f64::NAN, |b| b.impact_face_diameter_m),
    },
    Observable {
        name: "face_centre_plastic_strain",
        description: "plastic strain at the centre of a bar's impact face (NaN unless the particle is a bar)",
        measure: |s| s.bar.map_or(f64::NAN, |b| b.face_centre_plastic_strain),
    },
    Observable {
        name: "face_centre_temperature_k",
        description: "temperature at the centre of a bar's impact face (NaN unless the particle is a bar and temperature is tracked)",
        measure: |s| s.bar.and_then(|b| b.face_centre_temperature_k).unwrap_or(f64::NAN),
    },
    Observable {
        name: "particle_centre_y_m",
        description: "particle centre of mass above the initial substrate surface",
        measure: |s| s.impact.particle_centre_y_m,
    },
    Observable {
        name: "particle_velocity_y_m_per_s",
        description: "particle centre-of-mass velocity, y (up)",
        measure: |s| s.impact.particle_velocity_m_per_s[1],
    },
    Observable {
        name: "restitution",
        description: "particle centre-of-mass velocity away from the substrate over the impact speed (NaN at rest)",
        measure: |s| {
            let speed = s.speed();
            if speed > 0.0 { s.impact.particle_velocity_m_per_s[1] / speed } else { f64::NAN }
        },
    },
    Observable {
        name: "flattening_ratio",
        description: "width of the attached particle over its initial diameter",
        measure: |s| s.impact.flattening_ratio,
    },
    Observable {
        name: "height_ratio",
        description: "height of the attached particle over its initial diameter",
        measure: |s| s.impact.height_ratio,
    },
    Observable {
        name: "crater_depth_m",
        description: "largest downward displacement of the substrate's top surface",
        measure: |s| s.impact.crater_depth_m,
    },
    Observable {
        name: "crater_depth_over_d",
        description: "crater depth over the particle's initial diameter",
        measure: |s| s.impact.crater_depth_m / s.sim.plan.diameter_m(PARTICLE),
    },
    Observable {
        name: "crater_width_m",
        description: "width of the crater (see `Impact::crater_width_m`)",
        measure: |s| s.impact.crater_width_m,
    },
    Observable {
        name: "contact_length_m",
        description: "particle surface in contact with the substrate",
        measure: |s| s.impact.contact_length_m,
    },
    Observable {
        name: "active_bonds",
        description: "cohesive bonds holding",
        measure: |s| s.sim.bonds.as_ref().map_or(0.0, |b| b.counts.active as f64),
    },
    Observable {
        name: "broken_bonds",
        description: "cohesive bonds broken",
        measure: |s| s.sim.bonds.as_ref().map_or(0.0, |b| b.counts.broken as f64),
    },
    Observable {
        name: "particle_shear_elastic_energy_j_per_m",
        description: "elastic energy of the particle's deviatoric stress, Σ V s:s/(4G)",
        measure: |s| s.elastic.0,
    },
    Observable {
        name: "particle_volume_elastic_energy_j_per_m",
        description: "ESTIMATE of the particle's elastic compression energy, Σ V p²/(2K0)",
        measure: |s| s.elastic.1,
    },
];

/// The observable of the registry called `name`.
pub fn named(name: &str) -> Option<&'static Observable> {
    REGISTRY.iter().find(|o| o.name == name)
}

/// The names of every observable, for messages.
pub fn names() -> String {
    REGISTRY.iter().map(|o| o.name).collect::<Vec<_>>().join(", ")
}
