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
                // The project's one rule for the files it reads (`crate::files`).
                let what =
                    crate::files::special_kind(&m.file_type()).unwrap_or("not a regular file");
                not_a_file = Some(format!(
                    "{} is {what}, not a regular file: expected a mesh file",
                    p.display()
                ));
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

/// The largest mesh file read, bytes (256 MiB: a 5-million-triangle binary STL). A binary STL
/// is read as a stream of its triangles, the others whole.
pub const MAX_MESH_BYTES: u64 = 256 << 20;

/// The most points one convex hull is computed from, after the mesh's repeated vertices are
/// merged and the points inside the polytope of its extreme points are dropped
/// (`hull_input`): 100,000. parry's hull grows faster than linearly in its points when all
/// are on the hull (points on a sphere: 50,000 in 0.7 s, 100,000 in 2.1 s, 200,000 in 6.7 s,
/// 400,000 in 28 s); a larger mesh is refused with its counts: decimate it (a collision hull
/// needs no more).
pub const MAX_HULL_POINTS: usize = 100_000;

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

/// Why points whose box spans `lo..hi` may have no convex hull: all in one place, on a line or
/// in a plane.
fn degenerate(lo: Vector, hi: Vector) -> String {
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

/// The box of `v`: its lowest and highest corner.
fn bounds(v: &[Vector]) -> (Vector, Vector) {
    let lo = v
        .iter()
        .fold(Vector::splat(Real::INFINITY), |a, b| a.min(*b));
    let hi = v
        .iter()
        .fold(Vector::splat(Real::NEG_INFINITY), |a, b| a.max(*b));
    (lo, hi)
}

/// Distinct vertices, in the order first seen (a mesh repeats each vertex in about six
/// triangles; a binary STL in every triangle that has it).
#[derive(Default)]
struct Distinct {
    seen: std::collections::HashSet<[u32; 3]>,
    points: Vec<[f32; 3]>,
}

impl Distinct {
    fn push(&mut self, v: [f32; 3]) {
        // -0.0 and 0.0 are one point.
        let key = v.map(|x| if x == 0.0 { 0 } else { x.to_bits() });
        if self.seen.insert(key) {
            self.points.push(v);
        }
    }
}

/// The points a convex hull of `points` (distinct) needs: the extreme points along 13
/// directions (the axes, the face and the body diagonals) and the points outside the polytope
/// they span by more than `tol` (Akl and Toussaint's filter), `tol` the larger of 1e-6 of the
/// box's diagonal and 4 f32 roundings of the largest coordinate. A point dropped is inside
/// the hull or within `tol` of it: a box tessellated into a million triangles is its 8
/// corners, and the hull is the mesh's to within the precision of its coordinates.
fn hull_input(points: Vec<Vector>) -> Vec<Vector> {
    if points.len() < 64 {
        return points;
    }
    type V = nalgebra::Vector3<f64>;
    let f = |p: &Vector| V::new(p.x as f64, p.y as f64, p.z as f64);
    let mut dirs = vec![];
    for x in -1i8..=1 {
        for y in -1i8..=1 {
            for z in -1i8..=1 {
                // One of each opposite pair.
                if (x, y, z) > (0, 0, 0) {
                    dirs.push(V::new(x as f64, y as f64, z as f64));
                }
            }
        }
    }
    let mut extreme: Vec<usize> = vec![];
    for d in &dirs {
        let (mut lo, mut hi) = (0, 0);
        let (mut lo_v, mut hi_v) = (f(&points[0]).dot(d), f(&points[0]).dot(d));
        for (k, p) in points.iter().enumerate() {
            let x = f(p).dot(d);
            if x < lo_v {
                (lo, lo_v) = (k, x);
            }
            if x > hi_v {
                (hi, hi_v) = (k, x);
            }
        }
        for k in [lo, hi] {
            if !extreme.contains(&k) {
                extreme.push(k);
            }
        }
    }
    let corners: Vec<Vector> = extreme.iter().map(|&k| points[k]).collect();
    let Ok((v, faces)) = rapier3d::parry::transformation::try_convex_hull(&corners) else {
        return points;
    };
    let v: Vec<V> = v.iter().map(f).collect();
    if faces.len() < 4 || v.is_empty() {
        return points;
    }
    let (lo, hi) = bounds(&points);
    let big = [lo.abs().max_element(), hi.abs().max_element()]
        .into_iter()
        .fold(0.0f32, f32::max) as f64;
    let tol = (1e-6 * f(&(hi - lo)).norm()).max(4.0 * f32::EPSILON as f64 * big);
    let centre = v.iter().fold(V::zeros(), |a, b| a + b) / v.len() as f64;
    // Each face's outward unit normal and offset.
    let planes: Vec<(V, f64)> = faces
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|i| v[i as usize]);
            let n = (b - a).cross(&(c - a));
            let len = n.norm();
            if len <= 0.0 || !len.is_finite() {
                return None;
            }
            let n = n / len;
            let n = if n.dot(&(centre - a)) > 0.0 { -n } else { n };
            Some((n, n.dot(&a)))
        })
        .collect();
    if planes.len() < 4 {
        return points;
    }
    let mut keep = vec![false; points.len()];
    for &k in &extreme {
        keep[k] = true;
    }
    for (k, p) in points.iter().enumerate() {
        let p = f(p);
        if planes.iter().any(|(n, d)| n.dot(&p) - d > tol) {
            keep[k] = true;
        }
    }
    points
        .into_iter()
        .zip(keep)
        .filter_map(|(p, k)| k.then_some(p))
        .collect()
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
    if let Some(k) = scale.iter().position(|&x| x == 0.0) {
        return Err(format!(
            "{}: scale {:?} is 0 along {}: a flat mesh has no convex hull",
            path.display(),
            scale,
            ["x", "y", "z"][k]
        ));
    }
    let meshes: Vec<Vec<[f32; 3]>> = match binary_stl(path)? {
        Some(v) => vec![v],
        None => {
            let bytes = crate::files::read_bounded(path, MAX_MESH_BYTES)
                .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
            let loader = mesh_loader::Loader::default();
            let scene = if ext == "obj" {
                check_obj_faces(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
                // A collision shape needs no materials: `mtllib` is not read (a `mtllib
                // /dev/zero` read 2 GB).
                loader.load_obj_from_slice_with_reader(&bytes, path, |_| Ok(Vec::new()))
            } else {
                loader.load_stl_from_slice(&bytes, path)
            };
            let meshes = scene
                .map_err(|e| format!("{}: {e}", path.display()))?
                .meshes;
            drop(bytes);
            let mut out = vec![];
            for m in meshes {
                let mut d = Distinct::default();
                for (k, v) in m.vertices.into_iter().enumerate() {
                    finite(path, k, v)?;
                    d.push(v);
                }
                out.push(d.points);
            }
            out
        }
    };
    let s = Vector::new(scale[0] as Real, scale[1] as Real, scale[2] as Real);
    let mut out = vec![];
    for mesh in meshes {
        if mesh.len() < 4 {
            continue;
        }
        let vertices: Vec<Vector> = mesh
            .into_iter()
            .map(|v| Vector::new(v[0], v[1], v[2]) * s)
            .collect();
        let (lo, hi) = bounds(&vertices);
        let distinct = vertices.len();
        let vertices = hull_input(vertices);
        if vertices.len() > MAX_HULL_POINTS {
            return Err(format!(
                "{}: {distinct} distinct vertices, {} of them on or near its convex hull: a \
                 hull is computed from at most {MAX_HULL_POINTS} points \
                 (aerotail::urdf::MAX_HULL_POINTS, urdf/README.md); decimate the collision mesh",
                path.display(),
                vertices.len()
            ));
        }
        let (shape, pose) = MeshConverter::ConvexHull
            .convert(vertices, vec![])
            .map_err(|e| format!("{}: {e} ({})", path.display(), degenerate(lo, hi)))?;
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

/// `Err` naming vertex `k` (0-based) of `path` if it is not finite.
fn finite(path: &Path, k: usize, v: [f32; 3]) -> Result<(), String> {
    if v.iter().all(|x| x.is_finite()) {
        return Ok(());
    }
    Err(format!(
        "{}: vertex {} is {:?}: expected finite coordinates",
        path.display(),
        k + 1,
        v
    ))
}

/// The distinct vertices of a binary STL, recognised by its size (`84 + 50 n` bytes for `n`
/// triangles), so that a binary file whose 80-byte header starts with `solid` (common in
/// exported meshes) is not mistaken for ASCII; read as a stream of triangles (memory in the
/// distinct vertices, not the file: a 200 MB file took 6.9 GB read whole). `Ok(None)` if the
/// file is not binary STL.
fn binary_stl(path: &Path) -> Result<Option<Vec<[f32; 3]>>, String> {
    use std::io::Read as _;
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if ext.as_deref() != Some("stl") {
        return Ok(None);
    }
    let cannot = |e: std::io::Error| format!("{}: cannot read: {e}", path.display());
    let file = crate::files::open_regular(path).map_err(cannot)?;
    let len = file.metadata().map_err(cannot)?.len();
    if len > MAX_MESH_BYTES {
        return Err(format!(
            "{}: cannot read: {len} bytes, larger than {MAX_MESH_BYTES} bytes (the most a mesh \
             may have, aerotail::urdf::MAX_MESH_BYTES)",
            path.display()
        ));
    }
    let mut r = std::io::BufReader::with_capacity(1 << 16, file);
    let mut header = [0u8; 84];
    if len < 84 {
        return Ok(None);
    }
    r.read_exact(&mut header).map_err(cannot)?;
    let n = u32::from_le_bytes([header[80], header[81], header[82], header[83]]) as u64;
    if len != 84 + 50 * n {
        return Ok(None);
    }
    let mut d = Distinct::default();
    let mut t = [0u8; 50];
    for i in 0..n as usize {
        r.read_exact(&mut t).map_err(cannot)?;
        let f = |o: usize| f32::from_le_bytes([t[o], t[o + 1], t[o + 2], t[o + 3]]);
        for k in 0..3 {
            let o = 12 + 12 * k; // after the facet normal
            let v = [f(o), f(o + 4), f(o + 8)];
            finite(path, 3 * i + k, v)?;
            d.push(v);
        }
    }
    Ok(Some(d.points))
}
