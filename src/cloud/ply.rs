//! PLY point clouds (ASCII or binary): `x y z` and optional `nx ny nz` vertex properties.

use super::PointCloud;
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use ply_rs::ply::{
    Addable, DefaultElement, ElementDef, Encoding, Ply, Property, PropertyDef, PropertyType, ScalarType,
};
use std::path::Path;

/// Reads a PLY file's vertices as a cloud (with normals when all of nx, ny, nz are present).
pub fn read_ply(path: &Path) -> Result<PointCloud> {
    crate::files::check_size(path, crate::files::MAX_GEOMETRY_BYTES, "a point cloud")?;
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = std::io::BufReader::new(file);
    let parser = ply_rs::parser::Parser::<DefaultElement>::new();
    let ply = parser
        .read_ply(&mut reader)
        .map_err(|e| Error::file(path, format!("not a readable PLY file: {e}")))?;
    let vertices = ply
        .payload
        .get("vertex")
        .ok_or_else(|| Error::file(path, "no `vertex` element"))?;
    let scalar = |v: &DefaultElement, key: &str| -> Option<f64> {
        Some(match v.get(key)? {
            Property::Float(x) => *x as f64,
            Property::Double(x) => *x,
            Property::Char(x) => *x as f64,
            Property::UChar(x) => *x as f64,
            Property::Short(x) => *x as f64,
            Property::UShort(x) => *x as f64,
            Property::Int(x) => *x as f64,
            Property::UInt(x) => *x as f64,
            _ => return None,
        })
    };
    let mut points = Vec::with_capacity(vertices.len());
    let mut normals = Vec::with_capacity(vertices.len());
    let mut has_normals = true;
    for (i, v) in vertices.iter().enumerate() {
        let (Some(x), Some(y), Some(z)) = (scalar(v, "x"), scalar(v, "y"), scalar(v, "z")) else {
            return Err(Error::file(path, format!("vertex {i} lacks numeric x, y, z")));
        };
        points.push(Point3::new(x, y, z));
        match (scalar(v, "nx"), scalar(v, "ny"), scalar(v, "nz")) {
            (Some(a), Some(b), Some(c)) => normals.push(Vector3::new(a, b, c)),
            _ => has_normals = false,
        }
    }
    let normals = has_normals.then(|| {
        normals.into_iter().map(|n| n.try_normalize(1e-12).unwrap_or(Vector3::z())).collect()
    });
    PointCloud::new(points, normals).map_err(|e| Error::file(path, e.to_string()))
}

/// Writes a cloud as a binary little-endian PLY file (`double` coordinates and normals).
pub fn write_ply(path: &Path, cloud: &PointCloud) -> Result<()> {
    let mut ply = Ply::<DefaultElement>::new();
    ply.header.encoding = Encoding::BinaryLittleEndian;
    let mut element = ElementDef::new("vertex".to_string());
    let names: &[&str] =
        if cloud.normals().is_some() { &["x", "y", "z", "nx", "ny", "nz"] } else { &["x", "y", "z"] };
    for name in names {
        element
            .properties
            .add(PropertyDef::new(name.to_string(), PropertyType::Scalar(ScalarType::Double)));
    }
    ply.header.elements.add(element);
    let rows = cloud
        .points()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut row = DefaultElement::new();
            let mut values = vec![p.x, p.y, p.z];
            if let Some(ns) = cloud.normals() {
                values.extend_from_slice(ns[i].as_slice());
            }
            for (name, value) in names.iter().zip(values) {
                row.insert(name.to_string(), Property::Double(value));
            }
            row
        })
        .collect();
    ply.payload.insert("vertex".to_string(), rows);
    let mut file = std::io::BufWriter::new(std::fs::File::create(path).map_err(|e| Error::io(path, e))?);
    ply_rs::writer::Writer::new()
        .write_ply(&mut file, &mut ply)
        .map_err(|e| Error::io(path, e))?;
    Ok(())
}
