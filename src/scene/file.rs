//! The TOML scene file.
//!
//! ```toml
//! [[object]]
//! shape = "sphere"
//! center = [0, 0, 0]
//! radius = 1
//! transform = { scale = [2, 1, 1], rotate = { axis = [0, 1, 0], degrees = 30 }, translate = [0, 1, 0] }
//!
//! [[object]]
//! shape = "mesh"
//! file = "bunny.obj"          # relative to the scene file
//! ```
//!
//! Shapes: `sphere` (center, radius), `plane` (point, normal), `disk` (center,
//! normal, radius), `triangle` (a, b, c), `polygon` (vertices, planar; optional
//! `fill = "even-odd" | "nonzero"`; convex ones use the faster convex test), `mesh`
//! (file); the implicit surfaces, each in its own frame (axis y) and placed by
//! its transform: `ellipsoid` (radii = [a, b, c]), `cylinder` (radius;
//! optional y_min, y_max, default ±inf, and caps, default false), `cone`
//! (degrees = the half-angle, or slope = its tangent; apex at the origin;
//! y_min, y_max, caps as the cylinder's), `paraboloid` (radius at the rim,
//! height; optional cap), `hyperboloid` (sheets = 1 or 2, a, c; y_min, y_max,
//! caps), `quadric` (coefficients = the 10 numbers [A, B, C, D, E, F, G, H, I,
//! J] of A·x² + B·y² + C·z² + D·xy + E·xz + F·yz + G·x + H·y + I·z + J = 0;
//! optional clip = { min = [..], max = [..] }), `torus` (major, minor; about
//! the y axis). Every object takes an optional `transform`: `translate = [x, y, z]`,
//! `scale` = a number or `[x, y, z]`, `rotate = { axis = [x, y, z], degrees = a }`,
//! applied scale, then rotate, then translate; or `matrix` = 12 numbers, a row-major
//! 3×4 matrix, alone. Unknown keys are errors, reported with their line.
//!
//! Primitive ids follow the objects in file order, a mesh taking as many ids as it
//! has triangles. The renderer's sections (`camera`, `render`, `light`, `material`, and
//! an object's `material`) are read by `scene::parse_world`; geometry readers skip them.

use super::{Geometry, Scene};
use crate::accel::AccelKind;
use crate::io::{InputError, load_obj};
use crate::{
    Aabb, Cone, ConvexPolygon, Cylinder, Disk, Ellipsoid, FillRule, Hyperboloid, Instance, Paraboloid, Plane, Polygon,
    Quadric, Sheets, Sphere, Torus, Transform, Triangle,
};
use glam::{DVec3, Vec3};
use serde::Deserialize;
use std::boxed::Box;
use std::collections::HashMap;
use std::format;
use std::path::{Path, PathBuf};
use std::string::{String, ToString};
use std::vec::Vec;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneDesc {
    #[serde(default)]
    object: Vec<Spanned<ObjectEntry>>,
    // The renderer's sections, read by `scene::parse_world`; geometry readers skip them.
    #[serde(default, rename = "camera")]
    _camera: Option<serde::de::IgnoredAny>,
    #[serde(default, rename = "render")]
    _render: Option<serde::de::IgnoredAny>,
    #[serde(default, rename = "light")]
    _light: Option<serde::de::IgnoredAny>,
    #[serde(default, rename = "material")]
    _material: Option<serde::de::IgnoredAny>,
}

/// An object: its shape, and the renderer's material name.
#[derive(Deserialize)]
struct ObjectEntry {
    material: Option<String>,
    #[serde(flatten)]
    shape: ObjectDesc,
}

/// What the renderer needs to know of each object beyond its geometry.
pub(super) struct ObjectInfo {
    /// The object's line in the file.
    pub line: usize,
    /// The material it names.
    pub material: Option<String>,
    /// The mesh file, for a mesh object.
    pub mesh: Option<PathBuf>,
}

/// Reads a mesh file for the scene.
pub(super) type MeshLoader<'a> = dyn FnMut(&Path) -> Result<crate::TriangleMesh, InputError> + 'a;

type V3 = [f64; 3];

#[derive(Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
enum ObjectDesc {
    Sphere {
        center: V3,
        radius: f64,
        transform: Option<TransformDesc>,
    },
    Plane {
        point: V3,
        normal: V3,
        transform: Option<TransformDesc>,
    },
    Disk {
        center: V3,
        normal: V3,
        radius: f64,
        transform: Option<TransformDesc>,
    },
    Triangle {
        a: V3,
        b: V3,
        c: V3,
        transform: Option<TransformDesc>,
    },
    Polygon {
        vertices: Vec<V3>,
        fill: Option<FillDesc>,
        transform: Option<TransformDesc>,
    },
    Mesh {
        file: String,
        transform: Option<TransformDesc>,
    },
    Ellipsoid {
        radii: V3,
        transform: Option<TransformDesc>,
    },
    Cylinder {
        radius: f64,
        y_min: Option<f64>,
        y_max: Option<f64>,
        caps: Option<bool>,
        transform: Option<TransformDesc>,
    },
    Cone {
        degrees: Option<f64>,
        slope: Option<f64>,
        y_min: Option<f64>,
        y_max: Option<f64>,
        caps: Option<bool>,
        transform: Option<TransformDesc>,
    },
    Paraboloid {
        radius: f64,
        height: f64,
        cap: Option<bool>,
        transform: Option<TransformDesc>,
    },
    Hyperboloid {
        sheets: u8,
        a: f64,
        c: f64,
        y_min: Option<f64>,
        y_max: Option<f64>,
        caps: Option<bool>,
        transform: Option<TransformDesc>,
    },
    Quadric {
        coefficients: [f64; 10],
        clip: Option<ClipDesc>,
        transform: Option<TransformDesc>,
    },
    Torus {
        major: f64,
        minor: f64,
        transform: Option<TransformDesc>,
    },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ClipDesc {
    min: V3,
    max: V3,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum FillDesc {
    EvenOdd,
    Nonzero,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TransformDesc {
    translate: Option<V3>,
    scale: Option<ScaleDesc>,
    rotate: Option<RotateDesc>,
    matrix: Option<[f64; 12]>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum ScaleDesc {
    Uniform(f64),
    PerAxis(V3),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RotateDesc {
    axis: V3,
    degrees: f64,
}

/// Loads a scene file (meshes relative to its directory); every mesh and the top
/// level are accelerated by `accel`.
pub fn load_scene(path: &Path, accel: AccelKind) -> Result<Scene, InputError> {
    let bytes = crate::io::read_input(path)?;
    let text = String::from_utf8(bytes).map_err(|_| InputError::new(path, "not UTF-8"))?;
    parse_scene(&text, path, accel)
}

/// Loads an `.obj` mesh as a one-object scene or a `.toml` scene file, accelerated
/// by `accel`.
pub fn load_scene_or_mesh(path: &Path, accel: AccelKind) -> Result<Scene, InputError> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("obj") => {
            let mut scene = Scene::new();
            scene.push(Geometry::mesh(load_obj(path)?, accel));
            scene.accelerate(accel);
            Ok(scene)
        }
        Some("toml") => load_scene(path, accel),
        _ => Err(InputError::new(path, "unknown scene type: expected an .obj mesh or a .toml scene file")),
    }
}

/// Parses scene-file text; `path` names the file in errors and anchors mesh paths.
/// Meshes and the top level are accelerated by `accel`.
pub fn parse_scene(text: &str, path: &Path, accel: AccelKind) -> Result<Scene, InputError> {
    let (mut scene, _) = parse_objects(text, path, accel, &mut |p: &Path| load_obj(p))?;
    scene.accelerate(accel);
    Ok(scene)
}

/// The objects of a scene file (top level not accelerated) with what the renderer
/// needs of each, meshes read by `load_mesh` (once per file) and accelerated by
/// `accel`.
pub(super) fn parse_objects(
    text: &str,
    path: &Path,
    accel: AccelKind,
    load_mesh: &mut MeshLoader<'_>,
) -> Result<(Scene, Vec<ObjectInfo>), InputError> {
    let line_of = |offset: usize| text[..offset.min(text.len())].bytes().filter(|&b| b == b'\n').count() + 1;
    let desc: SceneDesc = toml::from_str(text).map_err(|e| {
        let message = e.message().replace('\n', " ");
        if let Some(span) = failing_object(text) {
            return InputError::at(path, line_of(key_offset(text, span, &message)), message);
        }
        match e.span() {
            Some(span) => InputError::at(path, line_of(key_offset(text, span, &message)), message),
            None => InputError::new(path, message),
        }
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut meshes: HashMap<PathBuf, Geometry> = HashMap::new();
    let mut scene = Scene::new();
    let mut infos = Vec::new();
    for object in desc.object {
        let line = line_of(object.span().start);
        let err = |m: String| InputError::at(path, line, m);
        let ObjectEntry { material, shape } = object.into_inner();
        let mesh = match &shape {
            ObjectDesc::Mesh { file, .. } => Some(base.join(file)),
            _ => None,
        };
        infos.push(ObjectInfo { line, material, mesh });
        let (geometry, transform) = build_object(shape, &base, accel, &mut meshes, load_mesh).map_err(|e| match e {
            BuildError::Message(m) => err(m),
            BuildError::Input(e) => e,
        })?;
        let geometry = match transform {
            Some(t) => Geometry::Instance(Box::new(Instance::new(geometry, t))),
            None => geometry,
        };
        scene.push(geometry);
    }
    Ok((scene, infos))
}

/// The span of the first object that fails to read on its own. The objects
/// are internally tagged by `shape`, so serde buffers each one and toml loses
/// the position of any error inside it (a missing key, a wrong length or
/// type): it reports the start of the whole array. Reading the objects again
/// one by one, as plain TOML values with their spans, finds the culprit.
fn failing_object(text: &str) -> Option<core::ops::Range<usize>> {
    #[derive(Deserialize)]
    struct Raw {
        #[serde(default)]
        object: Vec<Spanned<toml::Value>>,
    }
    let raw: Raw = toml::from_str(text).ok()?;
    raw.object.into_iter().find_map(|o| {
        let span = o.span();
        let mut value = o.into_inner();
        // The renderer's key is not the shape's.
        if let Some(t) = value.as_table_mut() {
            t.remove("material");
        }
        ObjectDesc::deserialize(value).err().map(|_| span)
    })
}

/// Where to point an error: for "unknown field `k`" the line of the key `k` in the
/// reported table (toml reports the table's header, not the key), for an unknown
/// shape the line of `shape`, else the span.
fn key_offset(text: &str, span: core::ops::Range<usize>, message: &str) -> usize {
    let key = if message.starts_with("unknown variant") {
        Some("shape")
    } else {
        message.strip_prefix("unknown field `").and_then(|m| m.split('`').next())
    };
    let (Some(key), Some(region)) = (key, text.get(span.start..)) else { return span.start };
    let mut offset = span.start;
    for (i, line) in region.split_inclusive('\n').enumerate() {
        let rest = line.trim_start();
        if i > 0 && rest.starts_with('[') {
            break; // the next table
        }
        if rest.strip_prefix(key).is_some_and(|r| r.trim_start().starts_with('=')) {
            return offset;
        }
        offset += line.len();
    }
    span.start
}

enum BuildError {
    Message(String),
    Input(InputError),
}

impl From<String> for BuildError {
    fn from(m: String) -> Self {
        BuildError::Message(m)
    }
}

fn v3(a: V3) -> Vec3 {
    DVec3::from(a).as_vec3()
}

fn finite(name: &str, x: f64) -> Result<f32, String> {
    let y = x as f32;
    if y.is_finite() { Ok(y) } else { Err(format!("{name} = {x} is not a finite f32")) }
}

fn point(name: &str, a: V3) -> Result<Vec3, String> {
    let p = v3(a);
    if p.is_finite() { Ok(p) } else { Err(format!("{name} = {a:?} is not finite")) }
}

/// An end of a y range: any f32 or ±∞ (TOML's `inf`, `-inf`), `default` when
/// absent; NaN and finite values beyond the f32 range are refused.
fn range_end(name: &str, x: Option<f64>, default: f32) -> Result<f32, String> {
    let Some(x) = x else { return Ok(default) };
    let y = x as f32;
    if x.is_nan() || (x.is_finite() && !y.is_finite()) {
        return Err(format!("{name} = {x} is not an f32 or ±inf"));
    }
    Ok(y)
}

/// The y range [y_min, y_max] of an axial quadric, infinite where not given.
fn y_range(y_min: Option<f64>, y_max: Option<f64>) -> Result<(f32, f32), String> {
    Ok((range_end("y_min", y_min, f32::NEG_INFINITY)?, range_end("y_max", y_max, f32::INFINITY)?))
}

fn build_object(
    desc: ObjectDesc,
    base: &Path,
    accel: AccelKind,
    meshes: &mut HashMap<PathBuf, Geometry>,
    load_mesh: &mut MeshLoader<'_>,
) -> Result<(Geometry, Option<Transform>), BuildError> {
    let (geometry, transform) = match desc {
        ObjectDesc::Sphere { center, radius, transform } => {
            let s = Sphere::new(point("center", center)?, finite("radius", radius)?)
                .ok_or_else(|| "a sphere needs a positive radius".to_string())?;
            (Geometry::Sphere(s), transform)
        }
        ObjectDesc::Plane { point: p, normal, transform } => {
            let pl = Plane::new(point("point", p)?, point("normal", normal)?)
                .ok_or_else(|| "a plane needs a non-zero normal".to_string())?;
            (Geometry::Plane(pl), transform)
        }
        ObjectDesc::Disk { center, normal, radius, transform } => {
            let d = Disk::new(point("center", center)?, point("normal", normal)?, finite("radius", radius)?)
                .ok_or_else(|| "a disk needs a non-zero normal and a positive radius".to_string())?;
            (Geometry::Disk(d), transform)
        }
        ObjectDesc::Triangle { a, b, c, transform } => {
            let t = Triangle::new(point("a", a)?, point("b", b)?, point("c", c)?);
            (Geometry::Triangle(t), transform)
        }
        ObjectDesc::Polygon { vertices, fill, transform } => {
            let vs: Vec<Vec3> = vertices.iter().map(|&v| point("vertex", v)).collect::<Result<_, _>>()?;
            let rule = match fill {
                Some(FillDesc::Nonzero) => FillRule::NonZero,
                _ => FillRule::EvenOdd,
            };
            // A convex outline gets the lecture's faster edge test; both rules agree
            // on convex polygons.
            let g = match ConvexPolygon::new(&vs) {
                Ok(p) => Geometry::ConvexPolygon(p),
                Err(_) => Geometry::Polygon(Polygon::with_rule(&vs, rule).map_err(|e| e.to_string())?),
            };
            (g, transform)
        }
        ObjectDesc::Mesh { file, transform } => {
            let mesh_path = base.join(&file);
            // Loaded and accelerated once however often the file is named (the
            // clone shares the Arc).
            let mesh = match meshes.get(&mesh_path) {
                Some(m) => m.clone(),
                None => {
                    let m = Geometry::mesh(load_mesh(&mesh_path).map_err(BuildError::Input)?, accel);
                    meshes.insert(mesh_path, m.clone());
                    m
                }
            };
            (mesh, transform)
        }
        ObjectDesc::Ellipsoid { radii, transform } => {
            let e = Ellipsoid::new(point("radii", radii)?)
                .ok_or_else(|| format!("an ellipsoid needs three positive radii (got {radii:?})"))?;
            (Geometry::Ellipsoid(e), transform)
        }
        ObjectDesc::Cylinder { radius, y_min, y_max, caps, transform } => {
            let (lo, hi) = y_range(y_min, y_max)?;
            let c = Cylinder::new(finite("radius", radius)?, lo, hi, caps.unwrap_or(false)).ok_or_else(|| {
                format!(
                    "a cylinder needs radius > 0 and y_min < y_max (got radius = {radius}, y_min = {lo}, y_max = {hi})"
                )
            })?;
            (Geometry::Cylinder(c), transform)
        }
        ObjectDesc::Cone { degrees, slope, y_min, y_max, caps, transform } => {
            let (lo, hi) = y_range(y_min, y_max)?;
            let caps = caps.unwrap_or(false);
            let range = format!("y_min = {lo}, y_max = {hi}");
            let c = match (degrees, slope) {
                (Some(d), None) => Cone::new(finite("degrees", d)?, lo, hi, caps).ok_or_else(|| {
                    format!("a cone needs 0 < degrees < 90 and y_min < y_max (got degrees = {d}, {range})")
                })?,
                (None, Some(k)) => Cone::with_slope(finite("slope", k)?, lo, hi, caps)
                    .ok_or_else(|| format!("a cone needs slope > 0 and y_min < y_max (got slope = {k}, {range})"))?,
                _ => {
                    return Err("a cone needs exactly one of `degrees` (the half-angle) and `slope` (its tangent)"
                        .to_string()
                        .into());
                }
            };
            (Geometry::Cone(c), transform)
        }
        ObjectDesc::Paraboloid { radius, height, cap, transform } => {
            let p = Paraboloid::new(finite("radius", radius)?, finite("height", height)?, cap.unwrap_or(false))
                .ok_or_else(|| {
                    format!("a paraboloid needs radius > 0 and height > 0 (got radius = {radius}, height = {height})")
                })?;
            (Geometry::Paraboloid(p), transform)
        }
        ObjectDesc::Hyperboloid { sheets, a, c, y_min, y_max, caps, transform } => {
            let sheets = match sheets {
                1 => Sheets::One,
                2 => Sheets::Two,
                n => return Err(format!("a hyperboloid has 1 or 2 sheets (got sheets = {n})").into()),
            };
            let (lo, hi) = y_range(y_min, y_max)?;
            let h = Hyperboloid::new(sheets, finite("a", a)?, finite("c", c)?, lo, hi, caps.unwrap_or(false))
                .ok_or_else(|| {
                    format!("a hyperboloid needs a > 0, c > 0 and y_min < y_max (got a = {a}, c = {c}, y_min = {lo}, y_max = {hi})")
                })?;
            (Geometry::Hyperboloid(h), transform)
        }
        ObjectDesc::Quadric { coefficients, clip, transform } => {
            let clip = match clip {
                Some(ClipDesc { min, max }) => {
                    let (lo, hi) = (point("clip.min", min)?, point("clip.max", max)?);
                    if !lo.cmple(hi).all() {
                        return Err(format!("a quadric's clip box needs min ≤ max (got {min:?}, {max:?})").into());
                    }
                    Some(Aabb::new(lo, hi))
                }
                None => None,
            };
            let q = Quadric::new(coefficients, clip).ok_or_else(|| {
                "a quadric needs 10 finite coefficients [A, B, C, D, E, F, G, H, I, J] of A·x² + B·y² + C·z² + D·xy + \
                 E·xz + F·yz + G·x + H·y + I·z + J, not all of A..I zero, within the f32 range once scaled, and a \
                 non-empty clip box (min ≤ max)"
                    .to_string()
            })?;
            (Geometry::Quadric(q), transform)
        }
        ObjectDesc::Torus { major, minor, transform } => {
            let t = Torus::new(finite("major", major)?, finite("minor", minor)?)
                .ok_or_else(|| format!("a torus needs 0 < minor < major (got major = {major}, minor = {minor})"))?;
            (Geometry::Torus(t), transform)
        }
    };
    let transform = transform.map(build_transform).transpose()?;
    Ok((geometry, transform))
}

fn build_transform(t: TransformDesc) -> Result<Transform, String> {
    if let Some(m) = t.matrix {
        if t.translate.is_some() || t.scale.is_some() || t.rotate.is_some() {
            return Err("transform: `matrix` cannot be combined with translate/scale/rotate".into());
        }
        return Transform::from_rows(m).ok_or_else(|| "transform: the matrix is singular or not finite".into());
    }
    let mut out = Transform::IDENTITY;
    if let Some(s) = t.scale {
        let s = match s {
            ScaleDesc::Uniform(k) => [k; 3],
            ScaleDesc::PerAxis(v) => v,
        };
        out = Transform::scale(v3(s)).ok_or_else(|| format!("transform: scale {s:?} must be finite and non-zero"))?;
    }
    if let Some(r) = t.rotate {
        let rot = Transform::rotate(v3(r.axis), r.degrees)
            .filter(|_| r.degrees.is_finite())
            .ok_or_else(|| "transform: rotate needs a non-zero axis and finite degrees".to_string())?;
        out = out.then(&rot).ok_or_else(|| "transform: scale then rotate overflows".to_string())?;
    }
    if let Some(tr) = t.translate {
        let tr = Transform::translate(point("translate", tr)?).ok_or_else(|| "transform: bad translate".to_string())?;
        out = out.then(&tr).ok_or_else(|| "transform: the composed transform overflows".to_string())?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Ray, Shape};

    fn parse(text: &str) -> Result<Scene, InputError> {
        parse_scene(text, Path::new("test.toml"), AccelKind::Auto)
    }

    #[test]
    fn ids_follow_objects() {
        let s = parse(
            "[[object]]\nshape = \"sphere\"\ncenter = [0, 0, -5]\nradius = 1\n\
             [[object]]\nshape = \"triangle\"\na = [0, 0, -2]\nb = [1, 0, -2]\nc = [0, 1, -2]\n",
        )
        .unwrap();
        assert_eq!(s.primitive_count(), 2);
        let h = s.intersect(&Ray::new(Vec3::new(0.1, 0.1, 0.0), -Vec3::Z)).unwrap();
        assert_eq!((h.prim, h.t), (1, 2.0));
        let h = s.intersect(&Ray::new(Vec3::new(-0.1, -0.1, 0.0), -Vec3::Z)).unwrap();
        assert_eq!(h.prim, 0);
    }

    #[test]
    fn unknown_key_names_its_line() {
        let e = parse("[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradiu = 1\n").unwrap_err();
        assert_eq!(e.line, Some(4), "{e}");
        assert!(e.message.contains("radiu"), "{e}");
        let e = parse("\n\n[[object]]\nshape = \"cube\"\n").unwrap_err();
        assert_eq!(e.line, Some(4), "{e}");
    }

    #[test]
    fn semantic_errors_name_the_object_line() {
        let e = parse("[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n\n[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = -1\n")
            .unwrap_err();
        assert_eq!(e.line, Some(6), "{e}");
    }

    #[test]
    fn implicit_shapes_parse_and_are_hit() {
        // One of each, at x = 0, 5, 10, ... along a row; a ray down -z through
        // each one's axis hits it (the quadric is a sphere of radius 1).
        let text = "\
[[object]]\nshape = \"ellipsoid\"\nradii = [1, 0.5, 0.5]\n\
[[object]]\nshape = \"cylinder\"\nradius = 0.5\ny_min = -1\ny_max = 1\ncaps = true\n\
transform = { rotate = { axis = [1, 0, 0], degrees = 90 }, translate = [5, 0, 0] }\n\
[[object]]\nshape = \"cone\"\ndegrees = 30\ny_min = 0\ny_max = 1\ncaps = true\n\
transform = { rotate = { axis = [1, 0, 0], degrees = 90 }, translate = [10, 0, 0] }\n\
[[object]]\nshape = \"paraboloid\"\nradius = 1\nheight = 1\ncap = true\n\
transform = { rotate = { axis = [1, 0, 0], degrees = 90 }, translate = [15, 0, 0] }\n\
[[object]]\nshape = \"hyperboloid\"\nsheets = 2\na = 1\nc = 0.5\ny_min = -1\ny_max = 1\n\
transform = { rotate = { axis = [1, 0, 0], degrees = 90 }, translate = [20, 0, 0] }\n\
[[object]]\nshape = \"quadric\"\ncoefficients = [1, 1, 1, 0, 0, 0, 0, 0, 0, -1]\ntransform = { translate = [25, 0, 0] }\n\
[[object]]\nshape = \"torus\"\nmajor = 1\nminor = 0.25\n\
transform = { rotate = { axis = [1, 0, 0], degrees = 90 }, translate = [30, 0, 0] }\n";
        let s = parse(text).unwrap();
        // Ids: ellipsoid 0; cylinder 1..3; cone 4..6; paraboloid 7..9;
        // hyperboloid 10; quadric 11; torus 12.
        assert_eq!(s.primitive_count(), 13);
        let down = |x: f32| s.intersect(&Ray::new(Vec3::new(x, 0.0, 10.0), -Vec3::Z));
        let want = [(0.0, 0, 9.5), (5.0, 3, 9.0), (10.0, 6, 9.0), (15.0, 9, 9.0), (20.0, 10, 9.5), (25.0, 11, 9.0)];
        for (x, prim, t) in want {
            let h = down(x).unwrap_or_else(|| panic!("x = {x}: a miss"));
            assert_eq!(h.prim, prim, "x = {x}: {h:?}");
            assert!((h.t - t).abs() < 1e-5, "x = {x}: {h:?}");
        }
        // The torus's hole at its centre, its tube at x = 30 + 1.
        assert!(down(30.0).is_none());
        let h = down(31.0).unwrap();
        assert_eq!(h.prim, 12);
        assert!((h.t - 9.75).abs() < 1e-5, "{h:?}");
    }

    #[test]
    fn implicit_shape_errors_name_the_object_line() {
        let bad = [
            ("shape = \"torus\"\nmajor = 1\nminor = 2\n", "0 < minor < major"),
            ("shape = \"torus\"\nmajor = 1\n", "minor"),
            ("shape = \"ellipsoid\"\nradii = [1, 0, 1]\n", "positive radii"),
            ("shape = \"cylinder\"\nradius = 1\ny_min = 2\ny_max = 1\n", "y_min < y_max"),
            ("shape = \"cylinder\"\nradius = 1\ny_min = nan\n", "y_min"),
            ("shape = \"cone\"\ndegrees = 30\nslope = 1\n", "exactly one"),
            ("shape = \"cone\"\ndegrees = 90\n", "degrees < 90"),
            ("shape = \"paraboloid\"\nradius = 1\nheight = -1\n", "height > 0"),
            ("shape = \"hyperboloid\"\nsheets = 3\na = 1\nc = 1\n", "1 or 2 sheets"),
            ("shape = \"quadric\"\ncoefficients = [0, 0, 0, 0, 0, 0, 0, 0, 0, 1]\n", "not all of A..I zero"),
            ("shape = \"quadric\"\ncoefficients = [1, 1, 1]\n", "10"),
            (
                "shape = \"quadric\"\ncoefficients = [1, 1, 1, 0, 0, 0, 0, 0, 0, -1]\nclip = { min = [1, 1, 1], max = [0, 0, 0] }\n",
                "clip",
            ),
        ];
        for (body, needle) in bad {
            let text = format!("[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n\n[[object]]\n{body}");
            let e = parse(&text).unwrap_err();
            assert!(e.line.is_some_and(|l| (6..=6 + body.lines().count()).contains(&l)), "{body}: {e}");
            assert!(e.message.contains(needle), "{body}: {e}");
        }
    }

    #[test]
    fn transform_order_is_scale_rotate_translate() {
        let s = parse(
            "[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n\
             transform = { scale = 2, rotate = { axis = [0, 0, 1], degrees = 90 }, translate = [10, 0, 0] }\n",
        )
        .unwrap();
        // Sphere of radius 2 at x = 10: a ray down the x axis hits at x = 8.
        let h = s.intersect(&Ray::new(Vec3::ZERO, Vec3::X)).unwrap();
        assert!((h.t - 8.0).abs() < 1e-5);
        let e = parse("[[object]]\nshape = \"sphere\"\ncenter = [0,0,0]\nradius = 1\ntransform = { matrix = [1,0,0,0, 0,1,0,0, 0,0,1,0], scale = 2 }\n")
            .unwrap_err();
        assert!(e.message.contains("matrix"));
    }
}
