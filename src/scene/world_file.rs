//! The renderer's sections of the scene file: camera, render settings, materials,
//! lights, and an object's material; OBJ meshes bring their vertex normals and MTL
//! materials (read by tobj, held to the kernel's triangle numbering).
//!
//! ```toml
//! [camera]                    # look-at with a vertical field of view ...
//! eye = [0, 1, 5]
//! target = [0, 0, 0]
//! up = [0, 1, 0]              # optional, default +y
//! fov = 40                    # degrees
//! width = 320                 # optional, default 320 x 240
//! height = 240
//! # ... or the lecture's: center, view, up, distance, left, right, bottom, top
//!
//! [render]                    # all optional
//! max_depth = 8
//! min_weight = 0.002
//! spp = 1
//! area = "stratified"         # grid | stratified | monte-carlo
//! area_samples = 4            # n for the n x n strategies, N for monte-carlo
//! background = [0, 0, 0]      # colours: [r, g, b] or one number
//! ambient = 0
//! ior = 1                     # of the medium around everything
//! seed = 0
//!
//! [[material]]
//! name = "glass"
//! diffuse = 0                 # Lambert albedo, default 0.7 grey
//! specular = 0                # highlight k_s, with shininess and
//! shininess = 0               #   highlight = "phong" | "blinn-phong"
//! mirror = 0                  # k_r
//! transparency = 1            # k_t
//! ior = 1.5
//! fresnel = "exact"           # off | schlick | exact
//! emission = 0
//! thin = false                # a sheet: no medium entered
//!
//! [[light]]
//! type = "point"              # position, intensity
//! # directional: direction, irradiance; spot: position, direction, intensity,
//! #   outer, inner (degrees); rectangle: corner, edge_u, edge_v, radiance,
//! #   two_sided; disk: center, normal, radius, radiance, two_sided; sphere:
//! #   center, radius, radiance
//!
//! [[object]]
//! shape = "sphere"
//! center = [0, 0, 0]
//! radius = 1
//! material = "glass"          # a [[material]] name; a mesh without one uses its MTL
//! ```

use super::file::{MeshLoader, parse_objects};
use crate::TriangleMesh;
use crate::accel::AccelKind;
use crate::io::{InputError, load_obj};
use crate::render::{
    AreaSampling, CameraSpec, FresnelMode, Highlight, Light, Material, MaterialBinding, RenderSettings, World,
};
use crate::{Camera, Shape};
use alloc::sync::Arc;
use glam::{DVec3, Vec3};
use serde::Deserialize;
use std::collections::HashMap;
use std::format;
use std::path::{Path, PathBuf};
use std::string::{String, ToString};
use std::vec::Vec;
use toml::Spanned;

type V3 = [f64; 3];

#[derive(Deserialize)]
struct WorldDesc {
    camera: Option<Spanned<CameraDesc>>,
    render: Option<Spanned<RenderDesc>>,
    #[serde(default)]
    material: Vec<Spanned<MaterialDesc>>,
    #[serde(default)]
    light: Vec<Spanned<LightDesc>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraDesc {
    eye: Option<V3>,
    target: Option<V3>,
    fov: Option<f64>,
    center: Option<V3>,
    view: Option<V3>,
    distance: Option<f64>,
    left: Option<f64>,
    right: Option<f64>,
    bottom: Option<f64>,
    top: Option<f64>,
    up: Option<V3>,
    width: Option<u32>,
    height: Option<u32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RenderDesc {
    max_depth: Option<u32>,
    min_weight: Option<f64>,
    spp: Option<u32>,
    area: Option<AreaDesc>,
    area_samples: Option<u32>,
    background: Option<ColorDesc>,
    ambient: Option<ColorDesc>,
    ior: Option<f64>,
    seed: Option<u64>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum AreaDesc {
    Grid,
    Stratified,
    MonteCarlo,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(untagged)]
enum ColorDesc {
    Gray(f64),
    Rgb(V3),
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum HighlightDesc {
    Phong,
    BlinnPhong,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum FresnelDesc {
    Off,
    Schlick,
    Exact,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialDesc {
    name: String,
    diffuse: Option<ColorDesc>,
    specular: Option<ColorDesc>,
    shininess: Option<f64>,
    highlight: Option<HighlightDesc>,
    mirror: Option<ColorDesc>,
    transparency: Option<ColorDesc>,
    ior: Option<f64>,
    fresnel: Option<FresnelDesc>,
    emission: Option<ColorDesc>,
    thin: Option<bool>,
}

#[derive(Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
enum LightDesc {
    Point {
        position: V3,
        intensity: ColorDesc,
    },
    Directional {
        direction: V3,
        irradiance: ColorDesc,
    },
    Spot {
        position: V3,
        direction: V3,
        intensity: ColorDesc,
        outer: f64,
        inner: Option<f64>,
    },
    Rectangle {
        corner: V3,
        edge_u: V3,
        edge_v: V3,
        radiance: ColorDesc,
        #[serde(default)]
        two_sided: bool,
    },
    Disk {
        center: V3,
        normal: V3,
        radius: f64,
        radiance: ColorDesc,
        #[serde(default)]
        two_sided: bool,
    },
    Sphere {
        center: V3,
        radius: f64,
        radiance: ColorDesc,
    },
}

fn v3(a: V3) -> Vec3 {
    DVec3::from(a).as_vec3()
}

fn color(c: ColorDesc) -> Vec3 {
    match c {
        ColorDesc::Gray(g) => Vec3::splat(g as f32),
        ColorDesc::Rgb(a) => v3(a),
    }
}

/// Loads a scene file as a [`World`] for the renderer (meshes relative to its
/// directory), every mesh and the top level accelerated by `accel`.
pub fn load_world(path: &Path, accel: AccelKind) -> Result<World, InputError> {
    let bytes = std::fs::read(path).map_err(|e| InputError::new(path, e.to_string()))?;
    let text = String::from_utf8(bytes).map_err(|_| InputError::new(path, "not UTF-8"))?;
    parse_world(&text, path, accel)
}

/// Parses scene-file text as a [`World`]; `path` names the file in errors and
/// anchors mesh paths. A file without a `[camera]` gets one looking at the scene's
/// bounds from +z.
///
/// ```
/// use lancer::scene::parse_world;
/// let text = r#"
/// [camera]
/// eye = [0, 0, 5]
/// target = [0, 0, 0]
/// fov = 40
/// [[material]]
/// name = "red"
/// diffuse = [0.8, 0.1, 0.1]
/// [[light]]
/// type = "point"
/// position = [0, 0, 5]
/// intensity = 10
/// [[object]]
/// shape = "sphere"
/// center = [0, 0, 0]
/// radius = 1
/// material = "red"
/// "#;
/// let world = parse_world(text, "demo.toml".as_ref(), Default::default()).unwrap();
/// assert_eq!((world.lights().len(), world.materials().len()), (1, 2));
/// ```
pub fn parse_world(text: &str, path: &Path, accel: AccelKind) -> Result<World, InputError> {
    let line_of = |offset: usize| text[..offset.min(text.len())].bytes().filter(|&b| b == b'\n').count() + 1;
    // Meshes read by tobj for their normals and MTL materials, remembered by file.
    let mut mtl: HashMap<PathBuf, MeshMaterials> = HashMap::new();
    let mut loader = |p: &Path| -> Result<TriangleMesh, InputError> {
        let (mesh, mats) = load_obj_with_mtl(p)?;
        mtl.insert(p.to_path_buf(), mats);
        Ok(mesh)
    };
    let (scene, infos) = parse_objects(text, path, accel, &mut loader as &mut MeshLoader<'_>)?;
    let desc: WorldDesc = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_of(s.start));
        let message = e.message().replace('\n', " ");
        match line {
            Some(l) => InputError::at(path, l, message),
            None => InputError::new(path, message),
        }
    })?;

    // The camera (needs the geometry's bounds when the file gives none).
    let camera = match desc.camera {
        Some(c) => {
            let line = line_of(c.span().start);
            camera_spec(c.into_inner()).map_err(|m| InputError::at(path, line, format!("camera: {m}")))?
        }
        None => default_camera(&scene.bounds()),
    };
    let mut world = World::new(camera);
    if let Some(r) = desc.render {
        let line = line_of(r.span().start);
        world.settings =
            render_settings(r.into_inner()).map_err(|m| InputError::at(path, line, format!("render: {m}")))?;
    }

    let mut names: HashMap<String, u32> = HashMap::new();
    for m in desc.material {
        let line = line_of(m.span().start);
        let err = |msg: &str| InputError::at(path, line, format!("material: {msg}"));
        let m = m.into_inner();
        if names.contains_key(&m.name) {
            return Err(err(&format!("`{}` is defined twice", m.name)));
        }
        let id = world.add_material(material(&m)).map_err(err)?;
        names.insert(m.name, id);
    }
    for l in desc.light {
        let line = line_of(l.span().start);
        let light = light(l.into_inner()).map_err(|m| InputError::at(path, line, format!("light: {m}")))?;
        world.add_light(light);
    }

    // MTL materials, added once per mesh file.
    let mut mtl_ids: HashMap<PathBuf, Arc<[u32]>> = HashMap::new();
    for (object, info) in scene.objects().iter().zip(&infos) {
        let binding = match (&info.material, &info.mesh) {
            (Some(name), _) => match names.get(name) {
                Some(&id) => MaterialBinding::Uniform(id),
                None => return Err(InputError::at(path, info.line, format!("unknown material `{name}`"))),
            },
            (None, Some(file)) => match mtl_ids.get(file) {
                Some(ids) => MaterialBinding::PerPrimitive(ids.clone()),
                None => match mtl.get(file) {
                    Some(mm) if !mm.materials.is_empty() => {
                        let mut ids = Vec::with_capacity(mm.materials.len());
                        for (k, m) in mm.materials.iter().enumerate() {
                            let id = world.add_material(*m).map_err(|e| {
                                InputError::new(file, format!("MTL material {k} ({}): {e}", mm.names[k]))
                            })?;
                            ids.push(id);
                        }
                        let per: Arc<[u32]> =
                            mm.per_triangle.iter().map(|m| m.map_or(0, |k| ids[k as usize])).collect();
                        mtl_ids.insert(file.clone(), per.clone());
                        MaterialBinding::PerPrimitive(per)
                    }
                    _ => MaterialBinding::Uniform(0),
                },
            },
            (None, None) => MaterialBinding::Uniform(0),
        };
        world.add_object_with(object.clone(), binding);
    }
    world.accelerate(accel);
    Ok(world)
}

fn camera_spec(c: CameraDesc) -> Result<CameraSpec, String> {
    let up = v3(c.up.unwrap_or([0.0, 1.0, 0.0]));
    let (nx, ny) = (c.width.unwrap_or(320), c.height.unwrap_or(240));
    if !crate::render::image_size_ok(nx, ny) {
        return Err(format!("{nx} x {ny} is not a valid image size"));
    }
    let lecture = [c.center.is_some(), c.view.is_some(), c.distance.is_some()];
    match (c.eye, c.target, c.fov) {
        (Some(eye), Some(target), Some(fov)) if !lecture.contains(&true) => {
            let (eye, target, vfov) = (v3(eye), v3(target), fov as f32);
            Camera::look_at(eye, target, up, vfov, nx, ny).map_err(|e| e.to_string())?;
            Ok(CameraSpec::LookAt { eye, target, up, vfov, nx, ny })
        }
        (None, None, None) => {
            let need = |x: Option<f64>, n: &str| x.map(|v| v as f32).ok_or_else(|| format!("`{n}` is missing"));
            let center = v3(c.center.ok_or(
                "give eye, target and fov, or the lecture's center, view, distance, left, right, bottom, top",
            )?);
            let view = v3(c.view.ok_or("`view` is missing")?);
            let extents =
                (need(c.left, "left")?, need(c.right, "right")?, need(c.bottom, "bottom")?, need(c.top, "top")?);
            let cam = Camera::new(center, view, up, need(c.distance, "distance")?, extents, nx, ny)
                .map_err(|e| e.to_string())?;
            Ok(CameraSpec::Lecture(cam))
        }
        _ => Err("give eye, target and fov (look-at), or center, view, distance, left, right, bottom, top".into()),
    }
}

/// Looking at the middle of `bounds` from +z, the whole box in a 40° view.
fn default_camera(bounds: &crate::Aabb) -> CameraSpec {
    let (centre, radius) = if bounds.is_finite() && !bounds.is_empty() {
        ((bounds.min + bounds.max) * 0.5, (bounds.max - bounds.min).length().max(1e-3) * 0.5)
    } else {
        (Vec3::ZERO, 1.0)
    };
    let eye = centre + Vec3::new(0.0, 0.0, radius / 20f32.to_radians().sin() * 1.1);
    CameraSpec::LookAt { eye, target: centre, up: Vec3::Y, vfov: 40.0, nx: 320, ny: 240 }
}

fn render_settings(r: RenderDesc) -> Result<RenderSettings, String> {
    let d = RenderSettings::default();
    let n = r.area_samples;
    let area = match r.area {
        None => match n {
            Some(n) => AreaSampling::Stratified { n },
            None => d.area,
        },
        Some(AreaDesc::Grid) => AreaSampling::Grid { n: n.unwrap_or(4) },
        Some(AreaDesc::Stratified) => AreaSampling::Stratified { n: n.unwrap_or(4) },
        Some(AreaDesc::MonteCarlo) => AreaSampling::MonteCarlo { samples: n.unwrap_or(16) },
    };
    let s = RenderSettings {
        max_depth: r.max_depth.unwrap_or(d.max_depth),
        min_weight: r.min_weight.map_or(d.min_weight, |w| w as f32),
        spp: r.spp.unwrap_or(d.spp),
        area,
        seed: r.seed.unwrap_or(d.seed),
        background: r.background.map_or(d.background, color),
        ambient: r.ambient.map_or(d.ambient, color),
        ambient_ior: r.ior.map_or(d.ambient_ior, |x| x as f32),
    };
    s.validate()?;
    Ok(s)
}

fn material(m: &MaterialDesc) -> Material {
    let d = Material::default();
    Material {
        diffuse: m.diffuse.map_or(d.diffuse, color),
        specular: m.specular.map_or(d.specular, color),
        shininess: m.shininess.map_or(d.shininess, |x| x as f32),
        highlight: match m.highlight {
            Some(HighlightDesc::BlinnPhong) => Highlight::BlinnPhong,
            _ => Highlight::Phong,
        },
        mirror: m.mirror.map_or(d.mirror, color),
        transparency: m.transparency.map_or(d.transparency, color),
        ior: m.ior.map_or(1.5, |x| x as f32),
        fresnel: match m.fresnel {
            None | Some(FresnelDesc::Off) => FresnelMode::Off,
            Some(FresnelDesc::Schlick) => FresnelMode::Schlick,
            Some(FresnelDesc::Exact) => FresnelMode::Exact,
        },
        emission: m.emission.map_or(d.emission, color),
        thin: m.thin.unwrap_or(false),
    }
}

fn light(l: LightDesc) -> Result<Light, String> {
    let bad = |what: &str| {
        format!("{what}: check that positions are finite, directions non-zero, colours finite and non-negative")
    };
    match l {
        LightDesc::Point { position, intensity } => {
            Light::point(v3(position), color(intensity)).ok_or_else(|| bad("point"))
        }
        LightDesc::Directional { direction, irradiance } => {
            Light::directional(v3(direction), color(irradiance)).ok_or_else(|| bad("directional"))
        }
        LightDesc::Spot { position, direction, intensity, outer, inner } => {
            let inner = inner.unwrap_or(outer);
            Light::spot(v3(position), v3(direction), color(intensity), outer as f32, inner as f32).ok_or_else(|| {
                "spot: needs 0 <= inner <= outer <= 180 degrees, a non-zero direction, finite values".into()
            })
        }
        LightDesc::Rectangle { corner, edge_u, edge_v, radiance, two_sided } => {
            Light::parallelogram(v3(corner), v3(edge_u), v3(edge_v), color(radiance), two_sided)
                .ok_or_else(|| "rectangle: the edges must be finite and not parallel".into())
        }
        LightDesc::Disk { center, normal, radius, radiance, two_sided } => {
            Light::disk(v3(center), v3(normal), radius as f32, color(radiance), two_sided)
                .ok_or_else(|| "disk: needs a positive radius and a non-zero normal".into())
        }
        LightDesc::Sphere { center, radius, radiance } => Light::sphere(v3(center), radius as f32, color(radiance))
            .ok_or_else(|| "sphere: needs a positive radius".into()),
    }
}

/// The MTL materials of a mesh and which one each triangle has.
struct MeshMaterials {
    names: Vec<String>,
    materials: Vec<Material>,
    per_triangle: Vec<Option<u32>>,
}

/// An OBJ mesh with its vertex normals (when every group has them) and MTL
/// materials, read by tobj and held to the kernel's numbering: the triangles must
/// be those of [`load_obj`], in the same order, or the file is refused.
fn load_obj_with_mtl(path: &Path) -> Result<(TriangleMesh, MeshMaterials), InputError> {
    let reference = load_obj(path)?;
    let opts = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
    let (models, mtl) = tobj::load_obj(path, &opts).map_err(|e| InputError::new(path, format!("tobj: {e}")))?;
    let (mut positions, mut normals, mut tris, mut per_triangle) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut all_normals = true;
    for m in &models {
        let mesh = &m.mesh;
        let base = positions.len() as u32;
        let nv = mesh.positions.len() / 3;
        positions.extend(mesh.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])));
        if mesh.normals.len() == mesh.positions.len() {
            normals.extend(mesh.normals.chunks_exact(3).map(|n| Vec3::new(n[0], n[1], n[2])));
        } else {
            all_normals = false;
            normals.extend(core::iter::repeat_n(Vec3::ZERO, nv));
        }
        for t in mesh.indices.chunks_exact(3) {
            tris.push([base + t[0], base + t[1], base + t[2]]);
            per_triangle.push(m.mesh.material_id.map(|k| k as u32));
        }
    }
    let same = tris.len() == reference.triangle_count()
        && tris.iter().enumerate().all(|(k, t)| t.map(|i| positions[i as usize]) == reference.triangle(k));
    if !same {
        return Err(InputError::new(path, "tobj's triangles differ from the OBJ reader's numbering"));
    }
    let mut mesh = TriangleMesh::new(positions, tris).map_err(|e| InputError::new(path, format!("{e:?}")))?;
    // Vertex normals that cannot be normalised (zero, NaN) leave the mesh flat.
    if all_normals && normals.iter().all(|n| n.is_finite() && n.length_squared() > 0.0) {
        mesh = mesh.with_normals(normals).map_err(|e| InputError::new(path, format!("{e:?}")))?;
    }
    let mtl = match mtl {
        Ok(m) => m,
        // No material used (no mtllib, or an unreadable one nobody refers to).
        Err(_) if models.iter().all(|m| m.mesh.material_id.is_none()) => Vec::new(),
        Err(e) => return Err(InputError::new(path, format!("MTL: {e}"))),
    };
    let names = mtl.iter().map(|m| m.name.clone()).collect();
    let materials = mtl.iter().map(mtl_material).collect();
    Ok((mesh, MeshMaterials { names, materials, per_triangle }))
}

/// An MTL material as the Whitted model: Kd the albedo, Ks and Ns the Phong
/// highlight; illum 3 and 5 make Ks the mirror weight (5 with Fresnel); a dissolve
/// d < 1 (or illum 4, 6, 7) transmits 1 − d with the index Ni (default 1.5) and
/// Fresnel; Ke the emission. Values are clamped so the material conserves energy.
fn mtl_material(m: &tobj::Material) -> Material {
    let c = |a: Option<[f32; 3]>| a.map_or(Vec3::ZERO, |v| Vec3::from(v).clamp(Vec3::ZERO, Vec3::ONE));
    let illum = m.illumination_model.unwrap_or(2);
    let ks = c(m.specular);
    let dissolve = m.dissolve.unwrap_or(1.0).clamp(0.0, 1.0);
    let transparent = dissolve < 1.0 || matches!(illum, 4 | 6 | 7);
    let mirror = if matches!(illum, 3 | 5 | 7) { ks } else { Vec3::ZERO };
    let mut transparency = if transparent { Vec3::splat(1.0 - dissolve).max(Vec3::splat(0.0)) } else { Vec3::ZERO };
    if matches!(illum, 4 | 6 | 7) && dissolve >= 1.0 {
        transparency = Vec3::ONE - mirror;
    }
    transparency = transparency.min(Vec3::ONE - mirror);
    let fresnel = if matches!(illum, 5..=7) || transparent { FresnelMode::Exact } else { FresnelMode::Off };
    Material {
        diffuse: c(m.diffuse) * dissolve,
        specular: if mirror == Vec3::ZERO { ks } else { Vec3::ZERO },
        shininess: m.shininess.unwrap_or(0.0).max(0.0),
        highlight: Highlight::Phong,
        mirror,
        transparency,
        ior: m.optical_density.filter(|x| x.is_finite() && *x > 0.0).unwrap_or(1.5),
        fresnel,
        emission: m.emissive.map_or(Vec3::ZERO, |e| Vec3::from(e).max(Vec3::ZERO)),
        thin: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<World, InputError> {
        parse_world(text, Path::new("test.toml"), AccelKind::Auto)
    }

    const BALL: &str = "[[object]]\nshape = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n";

    #[test]
    fn sections_build_the_world() {
        let w = parse(&format!(
            "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov = 30\nwidth = 64\nheight = 32\n\
             [render]\nspp = 4\narea = \"grid\"\narea_samples = 3\nbackground = [0.1, 0.2, 0.3]\n\
             [[material]]\nname = \"glass\"\ntransparency = 1\nfresnel = \"exact\"\nior = 1.33\ndiffuse = 0\n\
             [[light]]\ntype = \"disk\"\ncenter = [0, 3, 0]\nnormal = [0, -1, 0]\nradius = 0.5\nradiance = 4\n\
             {BALL}material = \"glass\"\n"
        ))
        .unwrap();
        assert_eq!(w.camera.resolution(), (64, 32));
        assert_eq!(w.settings.spp, 4);
        assert_eq!(w.settings.area, AreaSampling::Grid { n: 3 });
        assert_eq!(w.settings.background, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(w.area_lights().len(), 1);
        let (_, m) = w.material_at(0);
        assert_eq!((m.ior, m.fresnel, m.transparency), (1.33, FresnelMode::Exact, Vec3::ONE));
    }

    #[test]
    fn errors_name_their_line() {
        let e = parse(&format!("{BALL}material = \"nope\"\n")).unwrap_err();
        assert_eq!(e.line, Some(1), "{e}");
        assert!(e.message.contains("nope"), "{e}");
        let e = parse("[[light]]\ntype = \"point\"\nposition = [0, 0, 0]\nintensity = -1\n").unwrap_err();
        assert_eq!(e.line, Some(1), "{e}");
        let e = parse("\n[[material]]\nname = \"a\"\nmirror = 0.7\ntransparency = 0.7\n").unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
        assert!(e.message.contains("mirror + transparency"), "{e}");
        let e = parse("[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n").unwrap_err();
        assert!(e.message.contains("camera"), "{e}");
        let e = parse("[render]\nspp = 0\n").unwrap_err();
        assert!(e.message.contains("samples per pixel"), "{e}");
        let e = parse("[[light]]\ntype = \"laser\"\n").unwrap_err();
        assert!(e.message.contains("laser"), "{e}");
    }

    #[test]
    fn geometry_readers_accept_render_files() {
        let text = format!("[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov = 30\n{BALL}material = \"x\"\n");
        let s = super::super::parse_scene(&text, Path::new("t.toml"), AccelKind::Auto).unwrap();
        assert_eq!(s.primitive_count(), 1);
    }

    #[test]
    fn lecture_camera_and_default_camera() {
        let w = parse(&format!(
            "[camera]\ncenter = [0, 0, 5]\nview = [0, 0, -1]\ndistance = 1\nleft = -0.5\nright = 0.5\nbottom = -0.25\ntop = 0.25\nwidth = 40\nheight = 20\n{BALL}"
        ))
        .unwrap();
        assert!(matches!(w.camera, CameraSpec::Lecture(c) if c.nx == 40 && c.left == -0.5));
        let w = parse(BALL).unwrap();
        let cam = w.camera.camera(32, 24).unwrap();
        assert!(w.scene().intersect(&cam.ray(16, 12)).is_some(), "the default camera sees the scene");
    }
}
