//! VTK XML UnstructuredGrid (`.vtu`) writer with raw appended binary data.
//!
//! Hand-written on purpose: `vtkio` cannot write raw appended data, and the compressed output of
//! its 0.6 release is unreadable by ParaView; what we need is about 150 lines. The layout follows
//! what ParaView, VTK, meshio and pyvista all read:
//! - `version="1.0"`, `header_type="UInt64"`, `byte_order="LittleEndian"`, one `<Piece>`;
//! - every array is `format="appended"` in a single `<AppendedData encoding="raw">` block, each
//!   array being a UInt64 byte count followed by its little-endian values, at the `offset` given in
//!   the XML (counted from the byte after the `_` marker);
//! - points are always 3-component Float64; all cells are of one type (VTK_TRIANGLE = 5 in 2D,
//!   VTK_TETRA = 10 in 3D), with Int64 connectivity and *end* offsets (no leading 0);
//! - every array states `NumberOfComponents`, also scalars (`"1"`); 9-component arrays are shown
//!   as tensors by ParaView;
//! - binary only: VTK's ASCII reader mishandles `-inf`, binary data round-trips every value.

use super::atomic::write_atomic;
use nalgebra::Vector3;
use std::io;
use std::path::Path;

/// Values of one data array.
#[derive(Debug, Clone, Copy)]
pub enum VtuData<'a> {
    /// 64-bit floats (`type="Float64"`).
    Float64(&'a [f64]),
    /// 32-bit integers (`type="Int32"`), e.g. block ids.
    Int32(&'a [i32]),
}

impl VtuData<'_> {
    fn len(&self) -> usize {
        match self {
            VtuData::Float64(v) => v.len(),
            VtuData::Int32(v) => v.len(),
        }
    }

    fn type_name(&self) -> &'static str {
        match self {
            VtuData::Float64(_) => "Float64",
            VtuData::Int32(_) => "Int32",
        }
    }

    fn append_to(&self, out: &mut Vec<u8>) {
        match self {
            VtuData::Float64(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
            VtuData::Int32(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes())),
        }
    }
}

/// A named point or cell field: `components` values per point (or cell), interleaved.
#[derive(Debug, Clone, Copy)]
pub struct VtuField<'a> {
    /// Array name shown by ParaView.
    pub name: &'a str,
    /// Values per point or cell: 1 (scalar), 3 (vector), 9 (tensor, row-major), ...
    pub components: usize,
    /// The values, `components × count` of them.
    pub data: VtuData<'a>,
}

/// The geometry to write: `dim + 1` node indices per cell (triangles in 2D, tetrahedra in 3D).
#[derive(Debug, Clone, Copy)]
pub struct VtuMesh<'a> {
    /// Spatial dimension, 2 or 3.
    pub dim: usize,
    /// Point coordinates (z = 0 in 2D).
    pub points: &'a [Vector3<f64>],
    /// Flat connectivity, `dim + 1` point indices per cell.
    pub cells: &'a [usize],
}

/// Encodes the mesh and fields as a `.vtu` file and writes it atomically (see [`write_atomic`]).
/// Returns `InvalidInput` for inconsistent data, as [`encode_vtu`] describes.
pub fn write_vtu(path: &Path, mesh: &VtuMesh, point_data: &[VtuField], cell_data: &[VtuField]) -> io::Result<()> {
    let bytes = try_encode_vtu(mesh, point_data, cell_data)?;
    write_atomic(path, &bytes)
}

/// Encodes the mesh and fields as the bytes of a `.vtu` file.
///
/// # Panics
/// If the input is inconsistent; [`try_encode_vtu`] returns an error instead.
pub fn encode_vtu(mesh: &VtuMesh, point_data: &[VtuField], cell_data: &[VtuField]) -> Vec<u8> {
    try_encode_vtu(mesh, point_data, cell_data).unwrap_or_else(|e| panic!("{e}"))
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

/// Encodes the mesh and fields as the bytes of a `.vtu` file, checking them first.
///
/// Inconsistent input (dimension not 2 or 3, connectivity not a multiple of `dim + 1` or pointing
/// past the points, a field with no components or whose length is not `components × count`)
/// gives an `InvalidInput` error naming the problem (and the field), never a panic.
pub fn try_encode_vtu(mesh: &VtuMesh, point_data: &[VtuField], cell_data: &[VtuField]) -> io::Result<Vec<u8>> {
    let (npc, cell_type) = match mesh.dim {
        2 => (3usize, 5u8),
        3 => (4, 10),
        d => return Err(invalid(format!("VTU output: mesh dimension must be 2 or 3, got {d}"))),
    };
    if !mesh.cells.len().is_multiple_of(npc) {
        return Err(invalid(format!(
            "VTU output: connectivity length {} is not a multiple of {npc}",
            mesh.cells.len()
        )));
    }
    let n_points = mesh.points.len();
    let n_cells = mesh.cells.len() / npc;
    if let Some(&bad) = mesh.cells.iter().find(|&&n| n >= n_points) {
        return Err(invalid(format!("VTU output: a cell refers to point {bad}, but there are {n_points} points")));
    }
    for (fields, count, kind) in [(point_data, n_points, "point"), (cell_data, n_cells, "cell")] {
        for f in fields {
            if f.components == 0 || f.data.len() != f.components * count {
                return Err(invalid(format!(
                    "VTU output: {kind} field `{}` has {} values, expected {} components × {count} {kind}s",
                    f.name,
                    f.data.len(),
                    f.components
                )));
            }
        }
    }

    // Appended blocks, in the order the XML refers to them.
    let mut raw = Vec::new();
    let mut offsets = Vec::new();
    let mut block = |raw: &mut Vec<u8>, fill: &dyn Fn(&mut Vec<u8>)| {
        offsets.push(raw.len());
        let at = raw.len();
        raw.extend_from_slice(&[0; 8]);
        fill(raw);
        let n = (raw.len() - at - 8) as u64;
        raw[at..at + 8].copy_from_slice(&n.to_le_bytes());
    };
    for f in point_data.iter().chain(cell_data) {
        block(&mut raw, &|r| f.data.append_to(r));
    }
    block(&mut raw, &|r| mesh.points.iter().flat_map(|p| p.iter()).for_each(|x| r.extend_from_slice(&x.to_le_bytes())));
    block(&mut raw, &|r| mesh.cells.iter().for_each(|&n| r.extend_from_slice(&(n as i64).to_le_bytes())));
    block(&mut raw, &|r| (1..=n_cells).for_each(|c| r.extend_from_slice(&((c * npc) as i64).to_le_bytes())));
    block(&mut raw, &|r| r.extend(std::iter::repeat_n(cell_type, n_cells)));

    let mut x = String::new();
    x += "<?xml version=\"1.0\"?>\n";
    x += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
    x += "  <UnstructuredGrid>\n";
    x += &format!("    <Piece NumberOfPoints=\"{n_points}\" NumberOfCells=\"{n_cells}\">\n");
    let mut k = 0;
    let mut array = |x: &mut String, ty: &str, name: Option<&str>, comps: usize| {
        let name = name.map(|n| format!(" Name=\"{}\"", escape(n))).unwrap_or_default();
        x.push_str(&format!(
            "        <DataArray type=\"{ty}\"{name} NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{}\"/>\n",
            offsets[k]
        ));
        k += 1;
    };
    for (tag, fields) in [("PointData", point_data), ("CellData", cell_data)] {
        x.push_str(&format!("      <{tag}>\n"));
        for f in fields {
            array(&mut x, f.data.type_name(), Some(f.name), f.components);
        }
        x.push_str(&format!("      </{tag}>\n"));
    }
    x += "      <Points>\n";
    array(&mut x, "Float64", Some("Points"), 3);
    x += "      </Points>\n      <Cells>\n";
    array(&mut x, "Int64", Some("connectivity"), 1);
    array(&mut x, "Int64", Some("offsets"), 1);
    array(&mut x, "UInt8", Some("types"), 1);
    x += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";
    let mut out = x.into_bytes();
    out.extend_from_slice(&raw);
    out.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
    Ok(out)
}

/// Escapes a string for an XML attribute value.
pub(crate) fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            _ => o.push(c),
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    /// Attributes of the `DataArray` elements of the XML header, in order.
    fn arrays(xml: &str) -> Vec<HashMap<String, String>> {
        xml.split("<DataArray ")
            .skip(1)
            .map(|s| {
                let s = &s[..s.find("/>").unwrap()];
                s.split("\" ")
                    .filter_map(|kv| kv.split_once("=\""))
                    .map(|(k, v)| (k.trim().to_string(), v.trim_end_matches('"').to_string()))
                    .collect()
            })
            .collect()
    }

    /// Tags of `xml` are balanced (`<?...?>` and `<.../>` are self-contained).
    fn balanced(xml: &str) -> bool {
        let mut stack = Vec::new();
        let mut rest = xml;
        while let Some(i) = rest.find('<') {
            let j = match rest[i..].find('>') {
                Some(j) => i + j,
                None => return false,
            };
            let tag = &rest[i + 1..j];
            if tag.starts_with('?') || tag.ends_with('/') {
            } else if let Some(name) = tag.strip_prefix('/') {
                if stack.pop() != Some(name.trim().to_string()) {
                    return false;
                }
            } else {
                stack.push(tag.split_whitespace().next().unwrap_or("").to_string());
            }
            rest = &rest[j + 1..];
        }
        stack.is_empty()
    }

    /// Attributes of one `DataArray` and the bytes of its appended block.
    type Block = (HashMap<String, String>, Vec<u8>);

    /// Decodes the file: header XML, tail XML and one byte block per `DataArray`.
    fn decode(bytes: &[u8]) -> (String, Vec<Block>) {
        let marker = b"<AppendedData encoding=\"raw\">";
        let m = bytes.windows(marker.len()).position(|w| w == marker).unwrap();
        let us = m + bytes[m..].iter().position(|&b| b == b'_').unwrap();
        let header = std::str::from_utf8(&bytes[..us]).unwrap().to_string();
        let data = &bytes[us + 1..];
        let mut end = 0;
        let blocks: Vec<_> = arrays(&header)
            .into_iter()
            .map(|a| {
                let off: usize = a["offset"].parse().unwrap();
                let n = u64::from_le_bytes(data[off..off + 8].try_into().unwrap()) as usize;
                end = end.max(off + 8 + n);
                let block = data[off + 8..off + 8 + n].to_vec();
                (a, block)
            })
            .collect();
        let tail = std::str::from_utf8(&data[end..]).unwrap();
        assert_eq!(tail, "\n  </AppendedData>\n</VTKFile>\n");
        assert!(balanced(&format!("{header}{tail}")), "unbalanced XML:\n{header}{tail}");
        (header, blocks)
    }

    fn f64s(b: &[u8]) -> Vec<f64> {
        b.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
    }
    fn i64s(b: &[u8]) -> Vec<i64> {
        b.chunks_exact(8).map(|c| i64::from_le_bytes(c.try_into().unwrap())).collect()
    }
    fn i32s(b: &[u8]) -> Vec<i32> {
        b.chunks_exact(4).map(|c| i32::from_le_bytes(c.try_into().unwrap())).collect()
    }

    fn check(mesh: &VtuMesh, pd: &[VtuField], cd: &[VtuField], cell_type: u8) {
        let bytes = encode_vtu(mesh, pd, cd);
        let (header, blocks) = decode(&bytes);
        let npc = mesh.dim + 1;
        let n_cells = mesh.cells.len() / npc;
        assert!(header.contains(&format!("NumberOfPoints=\"{}\" NumberOfCells=\"{n_cells}\"", mesh.points.len())));
        assert_eq!(header.matches("<Piece").count(), 1);
        assert_eq!(blocks.len(), pd.len() + cd.len() + 4);
        for ((attrs, block), f) in blocks.iter().zip(pd.iter().chain(cd)) {
            assert_eq!(attrs["Name"], escape(f.name));
            assert_eq!(attrs["NumberOfComponents"], f.components.to_string());
            assert_eq!(attrs["type"], f.data.type_name());
            match f.data {
                // Bitwise comparison: -inf and NaN must survive too.
                VtuData::Float64(v) => {
                    assert_eq!(
                        f64s(block).iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                        v.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
                    )
                }
                VtuData::Int32(v) => assert_eq!(i32s(block), v),
            }
        }
        let geo = &blocks[pd.len() + cd.len()..];
        assert_eq!(geo[0].0["NumberOfComponents"], "3");
        assert_eq!(f64s(&geo[0].1), mesh.points.iter().flat_map(|p| p.iter().copied()).collect::<Vec<_>>());
        assert_eq!(geo[1].0["Name"], "connectivity");
        assert_eq!(i64s(&geo[1].1), mesh.cells.iter().map(|&n| n as i64).collect::<Vec<_>>());
        assert_eq!(geo[2].0["Name"], "offsets");
        assert_eq!(i64s(&geo[2].1), (1..=n_cells).map(|c| (c * npc) as i64).collect::<Vec<_>>());
        assert_eq!(geo[3].0["Name"], "types");
        assert_eq!(geo[3].1, vec![cell_type; n_cells]);
    }

    #[test]
    fn two_triangles_round_trip() {
        let points = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
        ];
        let cells = [0, 1, 2, 0, 2, 3];
        let u: Vec<f64> = (0..12).map(|i| i as f64 * 0.1 - 0.3).collect();
        let p = [1.0, f64::NEG_INFINITY, f64::NAN, -0.0];
        let sigma: Vec<f64> = (0..18).map(|i| (i as f64).sin()).collect();
        let ids = [0, 7];
        let pd = [
            VtuField { name: "displacement", components: 3, data: VtuData::Float64(&u) },
            VtuField { name: "p<&\"'>", components: 1, data: VtuData::Float64(&p) },
        ];
        let cd = [
            VtuField { name: "cauchy_stress", components: 9, data: VtuData::Float64(&sigma) },
            VtuField { name: "block_id", components: 1, data: VtuData::Int32(&ids) },
        ];
        check(&VtuMesh { dim: 2, points: &points, cells: &cells }, &pd, &cd, 5);
    }

    #[test]
    fn one_tetrahedron_round_trip_and_file() {
        let points = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
        ];
        let cells = [0, 1, 2, 3];
        let vm = [f64::MAX];
        let cd = [VtuField { name: "von_mises", components: 1, data: VtuData::Float64(&vm) }];
        let mesh = VtuMesh { dim: 3, points: &points, cells: &cells };
        check(&mesh, &[], &cd, 10);
        let path = std::env::temp_dir().join(format!("strata_vtu_{}.vtu", std::process::id()));
        write_vtu(&path, &mesh, &[], &cd).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), encode_vtu(&mesh, &[], &cd));
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn inconsistent_input_is_invalid_input() {
        let points = [Vector3::zeros(); 3];
        let mesh = VtuMesh { dim: 2, points: &points, cells: &[0, 1, 2] };
        let short = [1.0, 2.0];
        let bad = [VtuField { name: "pressure", components: 1, data: VtuData::Float64(&short) }];
        let e = try_encode_vtu(&mesh, &bad, &[]).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(e.to_string().contains("`pressure`"), "{e}");
        let e = try_encode_vtu(&mesh, &[], &bad).unwrap_err();
        assert!(e.to_string().contains("cell field `pressure`"), "{e}");
        let e = write_vtu(Path::new("/nonexistent/x.vtu"), &mesh, &bad, &[]).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        let e = try_encode_vtu(&VtuMesh { dim: 2, points: &points, cells: &[0, 1, 3] }, &[], &[]).unwrap_err();
        assert!(e.to_string().contains("point 3"), "{e}");
        assert!(try_encode_vtu(&VtuMesh { dim: 2, points: &points, cells: &[0, 1] }, &[], &[]).is_err());
        assert!(try_encode_vtu(&VtuMesh { dim: 1, points: &points, cells: &[0, 1] }, &[], &[]).is_err());
        let zero = [VtuField { name: "z", components: 0, data: VtuData::Int32(&[]) }];
        assert!(try_encode_vtu(&mesh, &zero, &[]).is_err());
    }
}
