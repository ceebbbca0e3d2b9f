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
//! (file). Every object takes an optional `transform`: `translate = [x, y, z]`,
//! `scale` = a number or `[x, y, z]`, `rotate = { axis = [x, y, z], degrees = a }`,
//! applied scale, then rotate, then translate; or `matrix` = 12 numbers, a row-major
//! 3×4 matrix, alone. Unknown keys are errors, reported with their line.
//!
//! Primitive ids follow the objects in file order, a mesh taking as many ids as it
//! has triangles. Later sections (camera, lights, materials) join this file.

use super::{Geometry, Scene};
use crate::accel::AccelKind;
use crate::io::{InputError, load_obj};
use crate::{ConvexPolygon, Disk, FillRule, Instance, Plane, Polygon, Sphere, Transform, Triangle};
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
    object: Vec<Spanned<ObjectDesc>>,
}

type V3 = [f64; 3];

#[derive(Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
enum ObjectDesc {
    Sphere { center: V3, radius: f64, transform: Option<TransformDesc> },
    Plane { point: V3, normal: V3, transform: Option<TransformDesc> },
    Disk { center: V3, normal: V3, radius: f64, transform: Option<TransformDesc> },
    Triangle { a: V3, b: V3, c: V3, transform: Option<TransformDesc> },
    Polygon { vertices: Vec<V3>, fill: Option<FillDesc>, transform: Option<TransformDesc> },
    Mesh { file: String, transform: Option<TransformDesc> },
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
    let bytes = std::fs::read(path).map_err(|e| InputError::new(path, e.to_string()))?;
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
    let line_of = |offset: usize| text[..offset.min(text.len())].bytes().filter(|&b| b == b'\n').count() + 1;
    let desc: SceneDesc = toml::from_str(text).map_err(|e| {
        let message = e.message().replace('\n', " ");
        match e.span() {
            Some(span) => InputError::at(path, line_of(key_offset(text, span, &message)), message),
            None => InputError::new(path, message),
        }
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut meshes: HashMap<PathBuf, Geometry> = HashMap::new();
    let mut scene = Scene::new();
    for object in desc.object {
        let line = line_of(object.span().start);
        let err = |m: String| InputError::at(path, line, m);
        let (geometry, transform) =
            build_object(object.into_inner(), &base, accel, &mut meshes).map_err(|e| match e {
                BuildError::Message(m) => err(m),
                BuildError::Input(e) => e,
            })?;
        let geometry = match transform {
            Some(t) => Geometry::Instance(Box::new(Instance::new(geometry, t))),
            None => geometry,
        };
        scene.push(geometry);
    }
    scene.accelerate(accel);
    Ok(scene)
}

/// Where to point an error: for "unknown field `k`" the line of the key `k` in the
/// reported table (toml reports the table's header, not the key), else the span.
fn key_offset(text: &str, span: core::ops::Range<usize>, message: &str) -> usize {
    let key = message.strip_prefix("unknown field `").and_then(|m| m.split('`').next());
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

fn build_object(
    desc: ObjectDesc,
    base: &Path,
    accel: AccelKind,
    meshes: &mut HashMap<PathBuf, Geometry>,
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
                    let m = Geometry::mesh(load_obj(&mesh_path).map_err(BuildError::Input)?, accel);
                    meshes.insert(mesh_path, m.clone());
                    m
                }
            };
            (mesh, transform)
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
