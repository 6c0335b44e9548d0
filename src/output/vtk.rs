//! VTK XML snapshots for ParaView: one `.vtu` (unstructured grid of vertex cells) per output time,
//! plus a `.pvd` collection that lists them with their times.
//!
//! A `.vtu` is binary, in the VTK XML "appended raw" encoding: the XML header declares every
//! `DataArray` with `format="appended"` and a byte `offset` into the `<AppendedData
//! encoding="raw">` section, which holds, after its `_` marker, each array in turn as a UInt64
//! byte count followed by the values as little-endian raw bytes (`header_type="UInt64"`,
//! `byte_order="LittleEndian"`). The reason is size: a 14 716-particle snapshot of Case A took
//! 3 121 137 bytes in the earlier ASCII encoding (9 significant digits) and takes 1 900 173 bytes
//! raw (0.61 of it; 129 bytes a particle with temperature, 146 since the two heat ledgers joined
//! it), and the values are exact (bit for bit the simulation's `f64`s), not rounded to text.
//!
//! Arrays: `position_m` (Float64, 3 components, z = 0) as the points; vertex cells
//! (`connectivity`, `offsets` Int64, `types` UInt8 = 1); point data `velocity_m_per_s` (3
//! components), `density_kg_per_m3`, `pressure_pa`, `von_mises_pa`, `plastic_strain`,
//! `temperature_k`, `viscous_heat_j_per_kg` and `plastic_heat_j_per_kg` (thermal runs only: the
//! heat each particle has received from the artificial viscosity and from plastic work), `failed` (1 for a particle failed in tension, under
//! `spall_model = "fail"` only), with a cohesive zone `bond_strength` (the largest
//! strength among a particle's unbroken bonds, 0..1; under `thermal_softening` also
//! `bond_capacity`, the largest of strength × the thermal factor of the bond's weaker side, the
//! fraction of σ0 the bond carries now) and, under an impulse activation,
//! `pair_impulse_max_pa_s` (the largest pair impulse among them) and `surface_impulse_pa_s` (the
//! particle's own: of its kernel-averaged pressure, or of its contact traction under
//! `contact_impulse`), `specific_internal_energy_j_per_kg`, `body_id`, `fixed` (all Float64).

use crate::sph::Simulation;
use crate::sph::contact::cohesive_zone::Softening;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// The values of one array, produced once while the appended section is written.
enum Values<'a> {
    Float64(Box<dyn Iterator<Item = f64> + 'a>),
    Int64(Box<dyn Iterator<Item = i64> + 'a>),
    UInt8(Box<dyn Iterator<Item = u8> + 'a>),
}

impl Values<'_> {
    fn type_name(&self) -> &'static str {
        match self {
            Values::Float64(_) => "Float64",
            Values::Int64(_) => "Int64",
            Values::UInt8(_) => "UInt8",
        }
    }

    fn value_bytes(&self) -> usize {
        match self {
            Values::Float64(_) | Values::Int64(_) => 8,
            Values::UInt8(_) => 1,
        }
    }

    /// Write the values as little-endian bytes; returns how many values were written.
    fn write_to(self, w: &mut impl Write) -> io::Result<usize> {
        let mut count = 0;
        match self {
            Values::Float64(it) => {
                for v in it {
                    w.write_all(&v.to_le_bytes())?;
                    count += 1;
                }
            }
            Values::Int64(it) => {
                for v in it {
                    w.write_all(&v.to_le_bytes())?;
                    count += 1;
                }
            }
            Values::UInt8(it) => {
                for v in it {
                    w.write_all(&[v])?;
                    count += 1;
                }
            }
        }
        Ok(count)
    }
}

/// One `DataArray`: `len` values (tuples × components).
struct Array<'a> {
    name: &'static str,
    components: usize,
    len: usize,
    values: Values<'a>,
}

impl Array<'_> {
    fn data_bytes(&self) -> u64 {
        (self.len * self.values.value_bytes()) as u64
    }
}

fn f64s<'a>(name: &'static str, components: usize, n: usize, it: impl Iterator<Item = f64> + 'a) -> Array<'a> {
    Array { name, components, len: n * components, values: Values::Float64(Box::new(it)) }
}

/// Write the particles of `sim` to `path` (a `.vtu` file).
pub fn write_vtu(path: &Path, sim: &Simulation) -> io::Result<()> {
    let p = &sim.particles;
    let st = &p.state;
    let n = p.len();
    let points = vec![f64s("position_m", 3, n, st.x.iter().flat_map(|x| [x.x, x.y, 0.0]))];
    let cells = vec![
        Array { name: "connectivity", components: 1, len: n, values: Values::Int64(Box::new(0..n as i64)) },
        Array { name: "offsets", components: 1, len: n, values: Values::Int64(Box::new(1..=n as i64)) },
        Array { name: "types", components: 1, len: n, values: Values::UInt8(Box::new(std::iter::repeat_n(1, n))) },
    ];
    let mut point_data = vec![
        f64s("velocity_m_per_s", 3, n, st.v.iter().flat_map(|v| [v.x, v.y, 0.0])),
        f64s("density_kg_per_m3", 1, n, st.rho.iter().copied()),
        f64s("pressure_pa", 1, n, p.p.iter().copied()),
        f64s("von_mises_pa", 1, n, st.s.iter().map(|s| s.von_mises_deviatoric())),
        f64s("plastic_strain", 1, n, (0..n).map(|i| st.eps_p.as_ref().map_or(0.0, |e| e[i]))),
    ];
    if let Some(t) = &st.temperature {
        point_data.push(f64s("temperature_k", 1, n, t.iter().copied()));
    }
    if let (Some(vh), Some(ph)) = (&st.viscous_heat, &st.plastic_heat) {
        point_data.push(f64s("viscous_heat_j_per_kg", 1, n, vh.iter().copied()));
        point_data.push(f64s("plastic_heat_j_per_kg", 1, n, ph.iter().copied()));
    }
    if let Some(f) = &st.failed {
        point_data.push(f64s("failed", 1, n, f.iter().map(|&f| if f { 1.0 } else { 0.0 })));
    }
    if let Some(b) = &sim.bonds {
        let (strength, impulse) = b.per_particle();
        point_data.push(f64s("bond_strength", 1, n, strength.into_iter()));
        let zone = sim.plan.contact.and_then(|c| c.cohesive_zone);
        if let Some(softening) = zone.and_then(|z| Softening::of(&z, st.temperature.as_deref(), p)) {
            point_data.push(f64s("bond_capacity", 1, n, b.capacity_per_particle(&softening).into_iter()));
        }
        if !b.surface_impulse_pa_s.is_empty() {
            point_data.push(f64s("pair_impulse_max_pa_s", 1, n, impulse.into_iter()));
            point_data.push(f64s("surface_impulse_pa_s", 1, n, b.surface_impulse_pa_s.iter().copied()));
        }
    }
    point_data.extend([
        f64s("specific_internal_energy_j_per_kg", 1, n, st.e.iter().copied()),
        f64s("body_id", 1, n, p.body.iter().map(|b| *b as f64)),
        f64s("fixed", 1, n, p.fixed.iter().map(|f| if *f { 1.0 } else { 0.0 })),
    ]);

    let mut w = BufWriter::new(std::fs::File::create(path)?);
    // XML header: each array's offset is where its byte count starts, counted from after `_`.
    let mut offset = 0u64;
    let mut declare = |w: &mut BufWriter<_>, arrays: &[Array]| -> io::Result<()> {
        for a in arrays {
            writeln!(
                w,
                "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{offset}\"/>",
                a.values.type_name(),
                a.name,
                a.components
            )?;
            offset += 8 + a.data_bytes();
        }
        Ok(())
    };
    write!(
        w,
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n\
         <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n<Points>\n"
    )?;
    declare(&mut w, &points)?;
    w.write_all(b"</Points>\n<Cells>\n")?;
    declare(&mut w, &cells)?;
    w.write_all(b"</Cells>\n<PointData>\n")?;
    declare(&mut w, &point_data)?;
    w.write_all(b"</PointData>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_")?;
    // Appended data, in the order declared.
    for a in points.into_iter().chain(cells).chain(point_data) {
        let (name, len) = (a.name, a.len);
        w.write_all(&a.data_bytes().to_le_bytes())?;
        let written = a.values.write_to(&mut w)?;
        if written != len {
            return Err(io::Error::other(format!("vtu array {name}: {written} values written, {len} declared")));
        }
    }
    w.write_all(b"\n</AppendedData>\n</VTKFile>\n")?;
    w.flush()
}

/// Write a `.pvd` collection of `(time_s, file name)` entries.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>")?;
    for (t, file) in entries {
        writeln!(f, "<DataSet timestep=\"{t:.9e}\" part=\"0\" file=\"{file}\"/>")?;
    }
    writeln!(f, "</Collection>\n</VTKFile>")?;
    f.flush()
}
