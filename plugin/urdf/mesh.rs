//! `<mesh>` collision shapes: resolving `package://` and relative paths, reading STL and OBJ.
//!
//! A mesh becomes its convex hull (the collision shape a dynamic body can use, as PyBullet and
//! MuJoCo do); a file of several meshes gives several hulls. COLLADA (`.dae`) is skipped with a
//! warning that names the file (a second XML parser only for it is not worth the build).

use std::path::{Path, PathBuf};

use rapier3d::math::{Real, Vector};
use rapier3d::prelude::{MeshConverter, SharedShape};

/// Where a `<mesh filename>` points, tried in order:
/// - `file:///abs/path` or an absolute path: itself;
/// - `package://PKG/rest`: `A/rest` for the nearest folder `A` named `PKG` among the URDF's
///   folder and its ancestors, then `A/PKG/rest` for each of them, then `DIR/PKG/rest` for each
///   `DIR` of `ROS_PACKAGE_PATH`; a `package://rest` without a package name is taken relative
///   to the URDF's folder and its ancestors;
/// - anything else: relative to the URDF's folder.
pub(super) fn resolve(filename: &str, urdf_dir: &Path) -> Result<PathBuf, String> {
    let mut tried = vec![];
    // A path that exists but is not a regular file is not "not found": say what it is.
    let mut not_a_file: Option<String> = None;
    let mut found = |p: PathBuf, tried: &mut Vec<PathBuf>| {
        match std::fs::metadata(&p) {
            Ok(m) if m.is_file() => return Some(p),
            Ok(m) if not_a_file.is_none() => {
                let what = if m.is_dir() {
                    "a directory"
                } else {
                    "not a regular file (a FIFO, socket or device)"
                };
                not_a_file = Some(format!("{} is {what}: expected a mesh file", p.display()));
            }
            _ => {}
        }
        tried.push(p);
        None
    };
    if let Some(rest) = filename.strip_prefix("file://") {
        if let Some(p) = found(PathBuf::from(rest), &mut tried) {
            return Ok(p);
        }
    } else if let Some(rest) = filename.strip_prefix("package://") {
        let (pkg, tail) = rest.split_once('/').unwrap_or((rest, ""));
        let ancestors: Vec<&Path> = urdf_dir.ancestors().collect();
        for a in &ancestors {
            if a.file_name().is_some_and(|n| n == pkg) {
                if let Some(p) = found(a.join(tail), &mut tried) {
                    return Ok(p);
                }
            }
        }
        for a in &ancestors {
            if let Some(p) = found(a.join(pkg).join(tail), &mut tried) {
                return Ok(p);
            }
        }
        if let Some(paths) = std::env::var_os("ROS_PACKAGE_PATH") {
            for dir in std::env::split_paths(&paths) {
                if let Some(p) = found(dir.join(pkg).join(tail), &mut tried) {
                    return Ok(p);
                }
            }
        }
    } else {
        let p = Path::new(filename);
        let p = if p.is_absolute() {
            p.to_path_buf()
        } else {
            urdf_dir.join(p)
        };
        if let Some(p) = found(p, &mut tried) {
            return Ok(p);
        }
    }
    if let Some(m) = not_a_file {
        return Err(m);
    }
    let tried: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
    Err(format!("file not found (tried {})", tried.join(", ")))
}

/// The largest mesh file read, bytes (256 MiB: a 5-million-triangle binary STL).
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// OBJ face indices start at 1 (negative ones count back from the last vertex): a 0 is a
/// malformed file, said with its line (the reader reported `face index out of bounds
/// (4294967295)`).
fn check_obj_faces(bytes: &[u8]) -> Result<(), String> {
    for (i, line) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = String::from_utf8_lossy(line);
        let mut tokens = line.split_whitespace();
        if tokens.next() != Some("f") {
            continue;
        }
        for t in tokens {
            for index in t.split('/').filter(|x| !x.is_empty()) {
                if index.parse::<i64>() == Ok(0) {
                    return Err(format!(
                        "line {}: face index 0 in `{t}`: OBJ indices start at 1 (negative \
                         ones count back from the last vertex)",
                        i + 1
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Why points may have no convex hull: all in one place, on a line or in a plane.
fn degenerate(v: &[Vector]) -> String {
    let lo = v
        .iter()
        .fold(Vector::splat(Real::INFINITY), |a, b| a.min(*b));
    let hi = v
        .iter()
        .fold(Vector::splat(Real::NEG_INFINITY), |a, b| a.max(*b));
    let e = hi - lo;
    let flat: Vec<&str> = [("x", e.x), ("y", e.y), ("z", e.z)]
        .iter()
        .filter(|(_, x)| *x <= 0.0)
        .map(|(n, _)| *n)
        .collect();
    if flat.is_empty() {
        "the vertices may be coplanar or collinear: a degenerate mesh has no convex hull".into()
    } else {
        format!(
            "the vertices have no extent along {}: a flat or degenerate mesh has no convex hull",
            flat.join(", ")
        )
    }
}

/// The result of reading a mesh file.
pub(super) enum MeshShapes {
    /// Convex hulls, one per mesh in the file.
    Hulls(Vec<SharedShape>),
    /// A format that is not read (COLLADA): skip it, with this warning.
    Skipped(String),
}

/// Reads `path` (STL or OBJ, by extension, any case) scaled by `scale` into convex hulls.
pub(super) fn load(path: &Path, scale: [f64; 3]) -> Result<MeshShapes, String> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "stl" | "obj" => {}
        "dae" => {
            return Ok(MeshShapes::Skipped(format!(
                "{}: COLLADA meshes are not read; the collision shape is left out",
                path.display()
            )))
        }
        other => {
            return Err(format!(
                "unknown mesh format `.{other}` (known: .stl, .obj; .dae is skipped)"
            ))
        }
    }
    let bytes = crate::files::read_bounded(path, MAX_MESH_BYTES)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let meshes: Vec<Vec<[f32; 3]>> = match binary_stl(path, &bytes) {
        Some(v) => vec![v],
        None => {
            let loader = mesh_loader::Loader::default();
            let scene = if ext == "obj" {
                check_obj_faces(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
                // A collision shape needs no materials: `mtllib` is not read (a `mtllib
                // /dev/zero` read 2 GB).
                loader.load_obj_from_slice_with_reader(&bytes, path, |_| Ok(Vec::new()))
            } else {
                loader.load_stl_from_slice(&bytes, path)
            };
            scene
                .map_err(|e| format!("{}: {e}", path.display()))?
                .meshes
                .into_iter()
                .map(|m| m.vertices)
                .collect()
        }
    };
    if let Some(k) = scale.iter().position(|&x| x == 0.0) {
        return Err(format!(
            "{}: scale {:?} is 0 along {}: a flat mesh has no convex hull",
            path.display(),
            scale,
            ["x", "y", "z"][k]
        ));
    }
    let s = Vector::new(scale[0] as Real, scale[1] as Real, scale[2] as Real);
    let mut out = vec![];
    for mesh in &meshes {
        if let Some(k) = mesh.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
            return Err(format!(
                "{}: vertex {} is {:?}: expected finite coordinates",
                path.display(),
                k + 1,
                mesh[k]
            ));
        }
        let vertices: Vec<Vector> = mesh
            .iter()
            .map(|v| Vector::new(v[0], v[1], v[2]) * s)
            .collect();
        if vertices.len() < 4 {
            continue;
        }
        let (shape, pose) = MeshConverter::ConvexHull
            .convert(vertices.clone(), vec![])
            .map_err(|e| format!("{}: {e} ({})", path.display(), degenerate(&vertices)))?;
        out.push(if pose == rapier3d::math::Pose::IDENTITY {
            shape
        } else {
            SharedShape::compound(vec![(pose, shape)])
        });
    }
    if out.is_empty() {
        return Err(format!(
            "{}: no mesh with at least 4 vertices",
            path.display()
        ));
    }
    Ok(MeshShapes::Hulls(out))
}

/// The vertices of a binary STL, recognised by its size (`84 + 50 n` bytes for `n` triangles),
/// so that a binary file whose 80-byte header starts with `solid` (common in exported meshes)
/// is not mistaken for ASCII. `None` if the file is not binary STL.
fn binary_stl(path: &Path, bytes: &[u8]) -> Option<Vec<[f32; 3]>> {
    let ext = path.extension()?.to_string_lossy().to_ascii_lowercase();
    if ext != "stl" {
        return None;
    }
    let n = u32::from_le_bytes(bytes.get(80..84)?.try_into().ok()?) as usize;
    if bytes.len() != 84 + 50 * n {
        return None;
    }
    let f = |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let mut v = Vec::with_capacity(3 * n);
    for t in 0..n {
        let base = 84 + 50 * t + 12; // skip the facet normal
        for k in 0..3 {
            let o = base + 12 * k;
            v.push([f(o), f(o + 4), f(o + 8)]);
        }
    }
    Some(v)
}
