//! Target `shapes`: every shape, alone and under an arbitrary transform, against
//! arbitrary rays (the `Shape` contract, [`crate::contract`]).

use crate::contract::{Expect, check_query};
use crate::input::{finite_f32, finite_vec3, magnitude, moderate, moderate_vec3, ray_at, wild_f32, wild_vec3};
use arbitrary::{Result, Unstructured};
use lancer::glam::Vec3;
use lancer::{
    Cone, ConvexPolygon, Cylinder, Disk, Ellipsoid, FillRule, Hyperboloid, Instance, Paraboloid, Plane, Polygon,
    Quadric, Shape, Sheets, Sphere, Transform, Triangle, TriangleMesh,
};

/// How many rays per shape (a shape is cheap to build; many rays per input let
/// the fuzzer explore rays, not just constructors).
const MAX_RAYS: usize = 16;

/// Panics if a shape built from `data` breaks the contract for a ray from `data`.
pub fn check(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(Some(subject)) = subject(&mut u) else { return };
    let b = subject.shape.bounds();
    let (target, scale) = if b.is_finite() && !b.is_empty() {
        (b.center(), b.extent().max_element())
    } else {
        (subject.anchor, subject.size)
    };
    for _ in 0..MAX_RAYS {
        let Ok(ray) = ray_at(&mut u, target, scale) else { return };
        check_query(subject.shape.as_ref(), &ray, subject.expect, &subject.name);
        if u.is_empty() {
            return;
        }
    }
}

/// A shape under test.
pub struct Subject {
    /// What it is, with its parameters (for the panic message).
    pub name: String,
    /// The shape.
    pub shape: Box<dyn Shape>,
    /// A point to aim at when the bounds are infinite.
    pub anchor: Vec3,
    /// Its size.
    pub size: f32,
    /// What the contract check may assume.
    pub expect: Expect,
}

/// A scalar parameter: usually a moderate number times a scale, sometimes wild.
fn param(u: &mut Unstructured, scale: f32) -> Result<f32> {
    Ok(if u.ratio(1u8, 8u8)? { wild_f32(u)? } else { moderate(u)? * scale })
}

/// A point: usually centre + moderate·scale, sometimes any finite or wild vector.
fn point(u: &mut Unstructured, center: Vec3, scale: f32) -> Result<Vec3> {
    Ok(match u.int_in_range(0u8..=15)? {
        0 => wild_vec3(u)?,
        1 => finite_vec3(u)?,
        _ => center + moderate_vec3(u)? * scale,
    })
}

/// The shape kinds, in decoding order.
pub const KINDS: [&str; 16] = [
    "Sphere",
    "Plane",
    "Disk",
    "Triangle",
    "ConvexPolygon",
    "Polygon (even-odd)",
    "Polygon (nonzero)",
    "TriangleMesh",
    "Ellipsoid",
    "Cylinder",
    "Cylinder (infinite)",
    "Cone",
    "Paraboloid",
    "Hyperboloid (one sheet)",
    "Hyperboloid (two sheets)",
    "Quadric",
];

/// Decodes a shape (`None`: its constructor refused the parameters, which is the
/// defined answer for them), possibly under an arbitrary transform.
pub fn subject(u: &mut Unstructured) -> Result<Option<Subject>> {
    let kind = u.choose_index(KINDS.len())?;
    let scale = if u.ratio(1u8, 4u8)? { magnitude(u, 30)? } else { magnitude(u, 3)? };
    let center = if u.ratio(1u8, 2u8)? { Vec3::ZERO } else { moderate_vec3(u)? * scale * magnitude(u, 3)? };
    let mut barycentric = false;
    // Inputs the name must carry for triage beyond kind, scale and centre.
    let mut detail = String::new();
    let shape: Option<Box<dyn Shape>> = match kind {
        0 => Sphere::new(point(u, center, scale)?, param(u, scale)?).map(|s| Box::new(s) as _),
        1 => Plane::new(point(u, center, scale)?, wild_vec3(u)?).map(|s| Box::new(s) as _),
        2 => Disk::new(point(u, center, scale)?, wild_vec3(u)?, param(u, scale)?).map(|s| Box::new(s) as _),
        3 => {
            barycentric = true;
            let v = [point(u, center, scale)?, point(u, center, scale)?, point(u, center, scale)?];
            detail = format!(", vertices {v:?}");
            Some(Box::new(Triangle::new(v[0], v[1], v[2])))
        }
        4..=6 => {
            let n = u.int_in_range(3usize..=8)?;
            let vs = outline(u, n, center, scale)?;
            detail = format!(", vertices {vs:?}");
            match kind {
                4 => ConvexPolygon::new(&vs).ok().map(|s| Box::new(s) as _),
                5 => Polygon::with_rule(&vs, FillRule::EvenOdd).ok().map(|s| Box::new(s) as _),
                _ => Polygon::with_rule(&vs, FillRule::NonZero).ok().map(|s| Box::new(s) as _),
            }
        }
        7 => {
            barycentric = true;
            let nv = u.int_in_range(1usize..=12)?;
            let positions: Vec<Vec3> = (0..nv).map(|_| point(u, center, scale)).collect::<Result<_>>()?;
            let nt = u.int_in_range(0usize..=16)?;
            let mut indices = Vec::with_capacity(nt);
            for _ in 0..nt {
                // Mostly valid indices; sometimes out of range (must be refused).
                let hi = if u.ratio(1u8, 32u8)? { nv as u32 + 3 } else { nv as u32 - 1 };
                indices.push([u.int_in_range(0..=hi)?, u.int_in_range(0..=hi)?, u.int_in_range(0..=hi)?]);
            }
            let finite = positions.iter().all(|p| p.is_finite());
            let in_range = indices.iter().flatten().all(|&i| (i as usize) < nv);
            detail = format!(", positions {positions:?}, triangles {indices:?}");
            match TriangleMesh::new(positions, indices) {
                Ok(mesh) => {
                    assert!(finite && in_range, "a mesh with NaN/inf vertices or bad indices was accepted");
                    let mesh = if u.ratio(1u8, 3u8)? {
                        let normals: Vec<Vec3> = (0..nv).map(|_| wild_vec3(u)).collect::<Result<_>>()?;
                        mesh.with_normals(normals).expect("as many normals as positions")
                    } else {
                        mesh
                    };
                    Some(Box::new(mesh) as _)
                }
                Err(e) => {
                    assert!(!(finite && in_range), "a valid mesh was refused: {e}");
                    None
                }
            }
        }
        8 => Ellipsoid::new(Vec3::new(param(u, scale)?, param(u, scale)?, param(u, scale)?)).map(|s| Box::new(s) as _),
        9 => Cylinder::new(param(u, scale)?, param(u, scale)?, param(u, scale)?, u.arbitrary()?)
            .map(|s| Box::new(s) as _),
        10 => Cylinder::infinite(param(u, scale)?).map(|s| Box::new(s) as _),
        11 => {
            let shape = if u.arbitrary()? {
                Cone::new(wild_f32(u)?, param(u, scale)?, param(u, scale)?, u.arbitrary()?)
            } else {
                Cone::with_slope(param(u, 1.0)?, param(u, scale)?, param(u, scale)?, u.arbitrary()?)
            };
            shape.map(|s| Box::new(s) as _)
        }
        12 => Paraboloid::new(param(u, scale)?, param(u, scale)?, u.arbitrary()?).map(|s| Box::new(s) as _),
        13 | 14 => {
            let sheets = if kind == 13 { Sheets::One } else { Sheets::Two };
            Hyperboloid::new(
                sheets,
                param(u, scale)?,
                param(u, scale)?,
                param(u, scale)?,
                param(u, scale)?,
                u.arbitrary()?,
            )
            .map(|s| Box::new(s) as _)
        }
        _ => {
            let mut c = [0.0f64; 10];
            for x in &mut c {
                *x = if u.ratio(1u8, 3u8)? { 0.0 } else { param(u, 1.0)? as f64 };
            }
            let clip = if u.arbitrary()? {
                let (a, b) = (point(u, center, scale)?, point(u, center, scale)?);
                Some(lancer::Aabb::new(a, b))
            } else {
                None
            };
            detail = format!(", coefficients {c:?}, clip {clip:?}");
            Quadric::new(c, clip).map(|s| Box::new(s) as _)
        }
    };
    let Some(shape) = shape else { return Ok(None) };
    let name = format!("{} (scale {scale:e}, centre {center}{detail})", KINDS[kind]);
    // Half the time under a transform: a composed scale/rotate/translate, or any
    // 3×4 matrix.
    if u.arbitrary()? {
        let Some((xf, desc)) = transform(u, scale)? else { return Ok(None) };
        return Ok(Some(Subject {
            name: format!("Instance<{name}> by {desc}"),
            anchor: xf.point(center),
            shape: Box::new(Instance::new(shape, xf)),
            size: scale,
            expect: Expect { barycentric, in_bounds: false },
        }));
    }
    Ok(Some(Subject { name, shape, anchor: center, size: scale, expect: Expect { barycentric, in_bounds: true } }))
}

/// Polygon vertices: a jittered circle in a random plane (convex or star), or any
/// points.
fn outline(u: &mut Unstructured, n: usize, center: Vec3, scale: f32) -> Result<Vec<Vec3>> {
    if u.ratio(1u8, 4u8)? {
        return (0..n).map(|_| point(u, center, scale)).collect();
    }
    let normal = moderate_vec3(u)?.try_normalize().unwrap_or(Vec3::Z);
    let (a, b) = normal.any_orthonormal_pair();
    let star = u.arbitrary::<bool>()?;
    (0..n)
        .map(|i| {
            let angle = (i as f32 + 0.8 * (moderate(u)?.abs() / 8.0)) * core::f32::consts::TAU / n as f32;
            let r = if star { 0.3 + 0.7 * moderate(u)?.abs() / 8.0 } else { 1.0 };
            Ok(center + (a * angle.cos() + b * angle.sin()) * r * scale)
        })
        .collect()
}

/// A transform (`None`: refused as singular or not finite) and how it was made.
pub fn transform(u: &mut Unstructured, scale: f32) -> Result<Option<(Transform, String)>> {
    if u.ratio(1u8, 4u8)? {
        let mut m = [0.0f64; 12];
        for x in &mut m {
            *x = wild_f32(u)? as f64;
        }
        return Ok(Transform::from_rows(m).map(|t| (t, format!("matrix {m:?}"))));
    }
    let s = Vec3::new(magnitude(u, 2)?, magnitude(u, 2)?, magnitude(u, 2)?);
    let axis = moderate_vec3(u)?;
    let degrees = finite_f32(u)? as f64;
    let t = moderate_vec3(u)? * scale * magnitude(u, 3)?;
    let xf = Transform::scale(s)
        .and_then(|x| Transform::rotate(axis, degrees).and_then(|r| x.then(&r)))
        .and_then(|x| Transform::translate(t).and_then(|tr| x.then(&tr)));
    Ok(xf.map(|x| (x, format!("scale {s}, rotate {degrees} about {axis}, translate {t}"))))
}
