//! `squirm export`: a checkpoint's 3-D flow and its bodies as VTK XML files for ParaView.
//!
//! - `<stem>.vti`, ImageData: one point per cell centre (origin dx/2 on every axis, spacing
//!   dx), point arrays `velocity` (3 components, named u, v, w), `p` and `solid` (UInt8, 1
//!   inside a body). Points at the centres rather than cell data on the cell boxes, so that
//!   ParaView's Slice interpolates the values linearly between centres, exactly as the
//!   `/fields/<plane>` samples do.
//! - `<stem>-bodies.vtp`, PolyData: one vertex per body (squirmers, then obstacles) with `id`,
//!   `kind` (0 squirmer, 1 obstacle), `radius` (the sphere radius; 0 for a cylinder or a wedge,
//!   which the third file draws), `orientation` (unit swimming direction; an obstacle's body x
//!   axis), `velocity` and `angular_velocity`.
//! - `<stem>-obstacles.vtp`, PolyData, when there are cylinders or wedges: each as its closed
//!   surface (two cap polygons over its outline and a quad per outline edge) in the lab frame.
//!
//! Binary data is appended raw (`encoding="raw"`, little-endian, UInt64 byte-count headers), as
//! VTK's own XML writers do by default. Floats in attributes are written in shortest round-trip
//! form. The simulated step and time are in each file's field data (`TimeValue` is the name
//! ParaView reads as the time).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::geometry::BodyShape;
use crate::geometry::rotate;
use crate::simulation::observe::CellCentredFields;

/// One body of the bodies file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportBody {
    pub id: u32,
    /// 0 squirmer, 1 obstacle.
    pub kind: u8,
    pub position: [f64; 3],
    /// Unit quaternion (w, x, y, z), body to lab.
    pub quaternion: [f64; 4],
    /// Unit swimming direction of a squirmer; an obstacle's body x axis.
    pub orientation: [f64; 3],
    pub velocity: [f64; 3],
    pub angular_velocity: [f64; 3],
    /// Sphere radius of a squirmer or a spherical obstacle; 0 for a cylinder or a wedge.
    pub radius: f64,
    /// An obstacle's shape; `None` for a squirmer.
    pub shape: Option<BodyShape>,
}

/// The files one export wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    pub fields: PathBuf,
    pub bodies: PathBuf,
    pub obstacles: Option<PathBuf>,
}

/// One appended array: VTK type name, component count, component names and its bytes.
struct Array<'a> {
    name: &'a str,
    vtk_type: &'static str,
    components: usize,
    component_names: &'a [&'a str],
    bytes: Vec<u8>,
}

fn f64_bytes(values: impl IntoIterator<Item = f64>) -> Vec<u8> {
    values.into_iter().flat_map(f64::to_le_bytes).collect()
}

fn i64_bytes(values: impl IntoIterator<Item = i64>) -> Vec<u8> {
    values.into_iter().flat_map(i64::to_le_bytes).collect()
}

/// The `<DataArray>` element of `array` at `offset` into the appended block.
fn data_array(array: &Array, offset: u64) -> String {
    let names: String =
        array.component_names.iter().enumerate().map(|(k, name)| format!(" ComponentName{k}=\"{name}\"")).collect();
    format!(
        "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"{names} format=\"appended\" offset=\"{offset}\"/>\n",
        array.vtk_type, array.name, array.components
    )
}

fn field_data(step: u64, time: f64) -> String {
    format!(
        "<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time}</DataArray>\n\
         <DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">{step}</DataArray>\n</FieldData>\n"
    )
}

/// Write the XML `head` (every element up to the appended block), then the arrays' bytes in
/// the order their offsets were computed.
fn write_file(path: &Path, head: &str, arrays: &[&Array]) -> std::io::Result<()> {
    let mut file = BufWriter::new(File::create(path)?);
    file.write_all(head.as_bytes())?;
    file.write_all(b"<AppendedData encoding=\"raw\">\n_")?;
    for array in arrays {
        file.write_all(&(array.bytes.len() as u64).to_le_bytes())?;
        file.write_all(&array.bytes)?;
    }
    file.write_all(b"\n</AppendedData>\n</VTKFile>\n")?;
    file.into_inner().map_err(|error| error.into_error())?.sync_all()
}

/// Offsets of each array in the appended block, in order.
fn offsets(arrays: &[&Array]) -> Vec<u64> {
    let mut offset = 0u64;
    arrays
        .iter()
        .map(|array| {
            let here = offset;
            offset += 8 + array.bytes.len() as u64;
            here
        })
        .collect()
}

const HEADER: &str = "<?xml version=\"1.0\"?>\n";

fn file_open(kind: &str) -> String {
    format!("{HEADER}<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n")
}

/// Write the three files: `fields` (a `.vti` path) and, beside it, `-bodies.vtp` and, when
/// there are cylinders or wedges, `-obstacles.vtp`.
pub fn write(
    fields_path: &Path,
    fields: &CellCentredFields,
    bodies: &[ExportBody],
    step: u64,
    time: f64,
) -> std::io::Result<Written> {
    let stem = fields_path.with_extension("");
    let sibling = |suffix: &str| {
        let mut name = stem.file_name().unwrap_or_default().to_os_string();
        name.push(suffix);
        stem.with_file_name(name)
    };
    write_fields(fields_path, fields, step, time)?;
    let bodies_path = sibling("-bodies.vtp");
    write_bodies(&bodies_path, bodies, step, time)?;
    let surfaces: Vec<&ExportBody> =
        bodies.iter().filter(|body| matches!(body.shape, Some(shape) if !is_sphere(&shape))).collect();
    let obstacles = if surfaces.is_empty() {
        None
    } else {
        let path = sibling("-obstacles.vtp");
        write_surfaces(&path, &surfaces, step, time)?;
        Some(path)
    };
    Ok(Written { fields: fields_path.to_path_buf(), bodies: bodies_path, obstacles })
}

fn is_sphere(shape: &BodyShape) -> bool {
    matches!(shape, BodyShape::Sphere { .. })
}

fn write_fields(path: &Path, fields: &CellCentredFields, step: u64, time: f64) -> std::io::Result<()> {
    let [nx, ny, nz] = fields.cells;
    let count = nx * ny * nz;
    let velocity = Array {
        name: "velocity",
        vtk_type: "Float64",
        components: 3,
        component_names: &["u", "v", "w"],
        bytes: f64_bytes(
            (0..count)
                .flat_map(|cell| (0..3).map(move |component| (cell, component)))
                .map(|(cell, component)| fields.velocity[component][cell]),
        ),
    };
    let pressure = Array {
        name: "p",
        vtk_type: "Float64",
        components: 1,
        component_names: &[],
        bytes: f64_bytes(fields.pressure.iter().copied()),
    };
    let solid =
        Array { name: "solid", vtk_type: "UInt8", components: 1, component_names: &[], bytes: fields.solid.clone() };
    let arrays = [&velocity, &pressure, &solid];
    let offsets = offsets(&arrays);
    let extent = format!("0 {} 0 {} 0 {}", nx - 1, ny - 1, nz - 1);
    let half = 0.5 * fields.spacing;
    let mut head = file_open("ImageData");
    head.push_str(&format!(
        "<ImageData WholeExtent=\"{extent}\" Origin=\"{half} {half} {half}\" Spacing=\"{0} {0} {0}\" Direction=\"1 0 0 0 1 0 0 0 1\">\n",
        fields.spacing
    ));
    head.push_str(&field_data(step, time));
    head.push_str(&format!("<Piece Extent=\"{extent}\">\n<PointData Scalars=\"p\" Vectors=\"velocity\">\n"));
    for (array, offset) in arrays.iter().zip(&offsets) {
        head.push_str(&data_array(array, *offset));
    }
    head.push_str("</PointData>\n<CellData>\n</CellData>\n</Piece>\n</ImageData>\n");
    write_file(path, &head, &arrays)
}

fn write_bodies(path: &Path, bodies: &[ExportBody], step: u64, time: f64) -> std::io::Result<()> {
    let vectors = |pick: fn(&ExportBody) -> [f64; 3]| f64_bytes(bodies.iter().flat_map(pick));
    let points = Array {
        name: "Points",
        vtk_type: "Float64",
        components: 3,
        component_names: &[],
        bytes: vectors(|b| b.position),
    };
    let point_data = [
        Array {
            name: "id",
            vtk_type: "Int64",
            components: 1,
            component_names: &[],
            bytes: i64_bytes(bodies.iter().map(|b| b.id as i64)),
        },
        Array {
            name: "kind",
            vtk_type: "UInt8",
            components: 1,
            component_names: &[],
            bytes: bodies.iter().map(|b| b.kind).collect(),
        },
        Array {
            name: "radius",
            vtk_type: "Float64",
            components: 1,
            component_names: &[],
            bytes: f64_bytes(bodies.iter().map(|b| b.radius)),
        },
        Array {
            name: "orientation",
            vtk_type: "Float64",
            components: 3,
            component_names: &[],
            bytes: vectors(|b| b.orientation),
        },
        Array {
            name: "velocity",
            vtk_type: "Float64",
            components: 3,
            component_names: &[],
            bytes: vectors(|b| b.velocity),
        },
        Array {
            name: "angular_velocity",
            vtk_type: "Float64",
            components: 3,
            component_names: &[],
            bytes: vectors(|b| b.angular_velocity),
        },
    ];
    let connectivity = Array {
        name: "connectivity",
        vtk_type: "Int64",
        components: 1,
        component_names: &[],
        bytes: i64_bytes(0..bodies.len() as i64),
    };
    let vertex_offsets = Array {
        name: "offsets",
        vtk_type: "Int64",
        components: 1,
        component_names: &[],
        bytes: i64_bytes(1..=bodies.len() as i64),
    };
    let mut arrays: Vec<&Array> = point_data.iter().collect();
    arrays.extend([&points, &connectivity, &vertex_offsets]);
    let offsets = offsets(&arrays);
    let mut head = file_open("PolyData");
    head.push_str("<PolyData>\n");
    head.push_str(&field_data(step, time));
    head.push_str(&format!(
        "<Piece NumberOfPoints=\"{0}\" NumberOfVerts=\"{0}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
        bodies.len()
    ));
    head.push_str("<PointData Scalars=\"radius\" Vectors=\"orientation\">\n");
    for (array, offset) in arrays.iter().zip(&offsets).take(point_data.len()) {
        head.push_str(&data_array(array, *offset));
    }
    head.push_str("</PointData>\n<Points>\n");
    head.push_str(&data_array(&points, offsets[point_data.len()]));
    head.push_str("</Points>\n<Verts>\n");
    head.push_str(&data_array(&connectivity, offsets[point_data.len() + 1]));
    head.push_str(&data_array(&vertex_offsets, offsets[point_data.len() + 2]));
    head.push_str("</Verts>\n</Piece>\n</PolyData>\n");
    write_file(path, &head, &arrays)
}

/// Cylinders and wedges as closed polygon surfaces in the lab frame; cell data `id`.
fn write_surfaces(path: &Path, obstacles: &[&ExportBody], step: u64, time: f64) -> std::io::Result<()> {
    let mut points: Vec<[f64; 3]> = Vec::new();
    let mut connectivity: Vec<i64> = Vec::new();
    let mut polygon_ends: Vec<i64> = Vec::new();
    let mut polygon_ids: Vec<i64> = Vec::new();
    for body in obstacles {
        let Some(shape) = body.shape else { continue };
        let outline = shape.in_plane_outline(64);
        let count = outline.len() as i64;
        let first = points.len() as i64;
        let half = 0.5 * shape.height();
        for z in [-half, half] {
            for vertex in &outline {
                let lab = rotate(body.quaternion, [vertex[0], vertex[1], z]);
                points.push([body.position[0] + lab[0], body.position[1] + lab[1], body.position[2] + lab[2]]);
            }
        }
        let mut polygon = |vertices: Vec<i64>| {
            connectivity.extend(vertices);
            polygon_ends.push(connectivity.len() as i64);
            polygon_ids.push(body.id as i64);
        };
        // Bottom seen from below and top from above are both counter-clockwise: outward.
        polygon((0..count).rev().map(|k| first + k).collect());
        polygon((0..count).map(|k| first + count + k).collect());
        for k in 0..count {
            let next = (k + 1) % count;
            polygon(vec![first + k, first + next, first + count + next, first + count + k]);
        }
    }
    let points_array = Array {
        name: "Points",
        vtk_type: "Float64",
        components: 3,
        component_names: &[],
        bytes: f64_bytes(points.iter().flatten().copied()),
    };
    let ids = Array {
        name: "id",
        vtk_type: "Int64",
        components: 1,
        component_names: &[],
        bytes: i64_bytes(polygon_ids.iter().copied()),
    };
    let connectivity_array = Array {
        name: "connectivity",
        vtk_type: "Int64",
        components: 1,
        component_names: &[],
        bytes: i64_bytes(connectivity),
    };
    let ends = Array {
        name: "offsets",
        vtk_type: "Int64",
        components: 1,
        component_names: &[],
        bytes: i64_bytes(polygon_ends.iter().copied()),
    };
    let arrays = [&ids, &points_array, &connectivity_array, &ends];
    let offsets = offsets(&arrays);
    let mut head = file_open("PolyData");
    head.push_str("<PolyData>\n");
    head.push_str(&field_data(step, time));
    head.push_str(&format!(
        "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
        points.len(),
        polygon_ends.len()
    ));
    head.push_str("<CellData Scalars=\"id\">\n");
    head.push_str(&data_array(&ids, offsets[0]));
    head.push_str("</CellData>\n<Points>\n");
    head.push_str(&data_array(&points_array, offsets[1]));
    head.push_str("</Points>\n<Polys>\n");
    head.push_str(&data_array(&connectivity_array, offsets[2]));
    head.push_str(&data_array(&ends, offsets[3]));
    head.push_str("</Polys>\n</Piece>\n</PolyData>\n");
    write_file(path, &head, &arrays)
}
