//! The actuated shape as binary glTF 2.0 (`.glb`): positions in metres (glTF's unit), smooth
//! vertex normals, and per-vertex colours (COLOR_0) of the bending energy density through the
//! report's colour map, so Blender, three.js and web viewers show what `shape.svg` shows. Both
//! energy densities ride along as the application attributes `_BENDING_DENSITY` and
//! `_STRETCHING_DENSITY`. The JSON is a sorted map and the buffer is laid out in a fixed order,
//! so the same mesh always gives the same bytes.

use super::shape::{colour_map, colour_top};
use crate::numeric::{cross3, sub3};
use crate::shell::ActuatedMesh;
use serde_json::json;

/// glTF's accessor component types and buffer-view targets.
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

/// Area-weighted average of the faces' values around each vertex (a face's value spread over
/// its corners), so colours blend across faces as a smooth surface is drawn.
pub(crate) fn vertex_values(mesh: &ActuatedMesh, face_value: &[f64]) -> Vec<f64> {
    let n = mesh.positions.len();
    let (mut sum, mut weight) = (vec![0.0; n], vec![0.0; n]);
    for (f, t) in mesh.faces.iter().enumerate() {
        let area = norm(face_normal(mesh, t)).max(1e-300);
        let v = face_value.get(f).copied().filter(|v| v.is_finite());
        for &k in t {
            sum[k] += area * v.unwrap_or(0.0);
            weight[k] += area;
        }
    }
    sum.iter()
        .zip(&weight)
        .map(|(s, w)| if *w > 0.0 { s / w } else { 0.0 })
        .collect()
}

fn face_normal(mesh: &ActuatedMesh, t: &[usize; 3]) -> [f64; 3] {
    let p = |k: usize| mesh.positions[t[k]];
    cross3(sub3(p(1), p(0)), sub3(p(2), p(0)))
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Unit vertex normals: the sum of the adjacent faces' area vectors, normalised; a vertex
/// with no area around it gets +z, so every normal is a unit vector as glTF requires.
pub(crate) fn vertex_normals(mesh: &ActuatedMesh) -> Vec<[f32; 3]> {
    let mut acc = vec![[0.0f64; 3]; mesh.positions.len()];
    for t in &mesh.faces {
        let n = face_normal(mesh, t);
        for &k in t {
            for c in 0..3 {
                acc[k][c] += n[c];
            }
        }
    }
    acc.iter()
        .map(|n| {
            let l = norm(*n);
            if l > 1e-300 && l.is_finite() {
                [(n[0] / l) as f32, (n[1] / l) as f32, (n[2] / l) as f32]
            } else {
                [0.0, 0.0, 1.0]
            }
        })
        .collect()
}

/// sRGB to linear light: glTF colours are linear, the colour map is in sRGB.
fn linear(c: f64) -> f32 {
    let c = c.clamp(0.0, 1.0);
    let l = if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    };
    l as f32
}

/// One attribute's bytes and its accessor description.
struct Block {
    bytes: Vec<u8>,
    count: usize,
    kind: &'static str,
    component: u32,
    target: u32,
    bounds: Option<([f32; 3], [f32; 3])>,
}

fn floats(values: impl IntoIterator<Item = f32>) -> Vec<u8> {
    values.into_iter().flat_map(f32::to_le_bytes).collect()
}

fn vec3_block(v: &[[f32; 3]], bounds: bool) -> Block {
    let b = bounds.then(|| {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in v {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    });
    Block {
        bytes: floats(v.iter().flatten().copied()),
        count: v.len(),
        kind: "VEC3",
        component: FLOAT,
        target: ARRAY_BUFFER,
        bounds: b,
    }
}

fn scalar_block(v: &[f64]) -> Block {
    Block {
        bytes: floats(v.iter().map(|&x| x as f32)),
        count: v.len(),
        kind: "SCALAR",
        component: FLOAT,
        target: ARRAY_BUFFER,
        bounds: None,
    }
}

/// The attribute blocks in buffer order: position, normal, colour, bending, stretching,
/// indices.
fn blocks(mesh: &ActuatedMesh) -> Vec<Block> {
    let positions: Vec<[f32; 3]> = mesh
        .positions
        .iter()
        .map(|p| p.map(|c| (c * 1e-3) as f32))
        .map(|p| p.map(|c| if c.is_finite() { c } else { 0.0 }))
        .collect();
    let bending = vertex_values(mesh, &mesh.bending_density);
    let stretching = vertex_values(mesh, &mesh.stretching_density);
    let top = colour_top(&bending);
    let colours: Vec<[f32; 3]> = bending
        .iter()
        .map(|&v| colour_map(v / top).map(linear))
        .collect();
    let indices: Vec<u8> = mesh
        .faces
        .iter()
        .flatten()
        .flat_map(|&k| (k as u32).to_le_bytes())
        .collect();
    vec![
        vec3_block(&positions, true),
        vec3_block(&vertex_normals(mesh), false),
        vec3_block(&colours, false),
        scalar_block(&bending),
        scalar_block(&stretching),
        Block {
            bytes: indices,
            count: 3 * mesh.faces.len(),
            kind: "SCALAR",
            component: UNSIGNED_INT,
            target: ELEMENT_ARRAY_BUFFER,
            bounds: None,
        },
    ]
}

/// The glTF JSON for `blocks` laid end to end in one buffer. Bounds are written as the exact
/// double of each float32, so a validator's comparison with the data is exact.
fn document(blocks: &[Block], name: &str) -> serde_json::Value {
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut offset = 0usize;
    for (i, b) in blocks.iter().enumerate() {
        views.push(json!({
            "buffer": 0, "byteOffset": offset, "byteLength": b.bytes.len(), "target": b.target
        }));
        let mut a = json!({
            "bufferView": i, "componentType": b.component, "count": b.count, "type": b.kind
        });
        if let Some((lo, hi)) = b.bounds {
            a["min"] = json!(lo.map(f64::from));
            a["max"] = json!(hi.map(f64::from));
        }
        accessors.push(a);
        offset += b.bytes.len();
    }
    json!({
        "asset": { "version": "2.0", "generator": concat!("ribbonfab ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0, "name": name }],
        "meshes": [{ "name": name, "primitives": [{
            "attributes": {
                "POSITION": 0, "NORMAL": 1, "COLOR_0": 2,
                "_BENDING_DENSITY": 3, "_STRETCHING_DENSITY": 4
            },
            "indices": 5, "material": 0, "mode": 4
        }]}],
        // A ribbon is a sheet: both sides are seen.
        "materials": [{
            "name": "energy density",
            "doubleSided": true,
            "pbrMetallicRoughness": { "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8 }
        }],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{ "byteLength": offset }],
    })
}

/// `data` padded with `pad` bytes to a multiple of four, as a chunk of `kind`.
fn chunk(out: &mut Vec<u8>, mut data: Vec<u8>, kind: &[u8; 4], pad: u8) {
    while !data.len().is_multiple_of(4) {
        data.push(pad);
    }
    out.extend((data.len() as u32).to_le_bytes());
    out.extend(kind);
    out.extend(data);
}

/// The mesh as a `.glb` file named `name` inside.
pub fn glb(mesh: &ActuatedMesh, name: &str) -> Vec<u8> {
    let blocks = blocks(mesh);
    let json = document(&blocks, name).to_string().into_bytes();
    let bin: Vec<u8> = blocks.into_iter().flat_map(|b| b.bytes).collect();
    let mut body = Vec::with_capacity(json.len() + bin.len() + 32);
    chunk(&mut body, json, b"JSON", b' ');
    chunk(&mut body, bin, b"BIN\0", 0);
    let mut out = Vec::with_capacity(body.len() + 12);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend(((body.len() + 12) as u32).to_le_bytes());
    out.extend(body);
    out
}
