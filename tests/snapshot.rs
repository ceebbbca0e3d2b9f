//! Snapshots a reviewer can read: a small fixed scene (every shape kind of the scene
//! file, a sphere and a mesh under a transform) seen by a fixed grid of camera rays, and the
//! scene's primitive-id layout. Any change of a hit (pixel, primitive, t to 4
//! significant digits, normal to 3 decimals) or of the id layout fails the test.
//!
//! Stable across platforms by construction: the camera is given by explicit
//! extents (no tan), and every printed number is checked to be at least 8 ulps away
//! from a rounding boundary of its printed precision, so ulp-level differences
//! between platforms (libm, FMA) cannot change the text. If an edit to the scene
//! puts a value on a boundary, `stable` panics and names it: nudge the scene.
//!
//! Accept a changed snapshot with `INSTA_UPDATE=always cargo test --test snapshot`
//! after reading the diff.

use lancer::accel::AccelKind;
use lancer::scene::{Geometry, Scene, parse_scene};
use lancer::{Camera, Shape, glam::Vec3};
use std::fmt::Write;
use std::sync::atomic::{AtomicUsize, Ordering};

const SCENE: &str = r#"
# A floor, a ball, an ellipsoid (a unit sphere under a transform), a disk, a
# triangle, a convex pentagon and a non-convex L-shaped polygon.

[[object]]
shape = "plane"
point = [0, -0.5, 0]
normal = [0, 1, 0]

[[object]]
shape = "sphere"
center = [-1.4, 0.15, -0.3]
radius = 0.6

[[object]]
shape = "disk"
center = [1.5, 0.2, -0.4]
normal = [-0.3, 0.1, 1]
radius = 0.45

[[object]]
shape = "triangle"
a = [-0.55, -0.45, 1.1]
b = [0.25, -0.4, 1.3]
c = [-0.2, 0.35, 0.9]

[[object]]
shape = "polygon"          # convex: the scene takes the convex edge test
vertices = [[-0.3, 0.9, -1.5], [0.35, 0.95, -1.5], [0.55, 1.45, -1.5], [0.0, 1.8, -1.5], [-0.5, 1.4, -1.5]]

[[object]]
shape = "polygon"          # non-convex (an L): the general even-odd test
vertices = [[1.0, 0.8, -1.0], [2.0, 0.8, -1.0], [2.0, 1.2, -1.0], [1.4, 1.2, -1.0], [1.4, 1.9, -1.0], [1.0, 1.9, -1.0]]

[[object]]
shape = "sphere"
center = [0, 0, 0]
radius = 1
transform = { scale = [0.35, 0.7, 0.35], rotate = { axis = [0, 0, 1], degrees = 30 }, translate = [0.45, 0.15, 0.2] }

[[object]]
shape = "mesh"             # a quad (fan-triangulated: ids 7, 8) under a gable (id 9)
file = "gable.obj"

[[object]]
shape = "mesh"             # the same mesh again, turned and moved: ids 10..13
file = "gable.obj"
transform = { rotate = { axis = [0, 1, 0], degrees = 25 }, translate = [3.9, 0, -0.8] }
"#;

/// The mesh file, written next to the scene: the project's fixtures belong to
/// another part of the tree, and the scene file anchors mesh paths at its own.
const GABLE_OBJ: &str = "v -2.5 1.9 -1\nv -1.45 1.9 -1\nv -1.45 2.3 -1\nv -2.5 2.3 -1\nv -1.975 2.65 -1\n\
                         f 1 2 3 4\nf 4 3 5\n";

fn scene() -> Scene {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "lancer-snapshot-{}-{}",
        std::process::id(),
        NEXT.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    std::fs::write(dir.join("gable.obj"), GABLE_OBJ).expect("the mesh file");
    let scene = parse_scene(SCENE, &dir.join("snapshot.toml"), AccelKind::Auto).expect("the snapshot scene parses");
    std::fs::remove_dir_all(&dir).ok();
    scene
}

/// 16 × 12 pixels, image plane at d = 1 with off-centre extents
/// [−0.42, 0.4] × [−0.32, 0.3] (l ≠ −r, b ≠ −t: the lecture's general form).
fn camera() -> Camera {
    Camera::new(Vec3::new(0.05, 0.55, 6.0), Vec3::new(0.0, 0.0, -1.0), Vec3::Y, 1.0, (-0.42, 0.4, -0.32, 0.3), 16, 12)
        .expect("a valid camera")
}

/// `x` rounded to `decimals` decimals, after checking that it is at least 8 ulps
/// (relative to |x|, and at least 8·2⁻²⁴ absolute) from the rounding boundary
/// between two printed values, so that the text cannot change with the last bits.
fn stable(x: f32, decimals: usize, what: &str) -> String {
    let scaled = x as f64 * 10f64.powi(decimals as i32);
    let boundary = scaled.floor() + 0.5;
    let margin = 8.0 * f32::EPSILON as f64 * scaled.abs().max(10f64.powi(decimals as i32));
    assert!(
        (scaled - boundary).abs() > margin,
        "{what} = {x} is within 8 ulps of a rounding boundary at {decimals} decimals: nudge the scene"
    );
    let s = format!("{x:.decimals$}");
    // −0.000 and 0.000 are the same value; print one of them.
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// t to 4 significant digits (t > 0 here: decimals = 3 − ⌊log₁₀ t⌋).
fn t4(t: f32) -> String {
    let decimals = (3 - t.log10().floor() as i32).max(0) as usize;
    stable(t, decimals, "t")
}

fn kind(g: &Geometry) -> String {
    match g {
        Geometry::Sphere(_) => "sphere".into(),
        Geometry::Plane(_) => "plane".into(),
        Geometry::Disk(_) => "disk".into(),
        Geometry::Triangle(_) => "triangle".into(),
        Geometry::ConvexPolygon(_) => "convex polygon".into(),
        Geometry::Polygon(_) => "polygon".into(),
        Geometry::Ellipsoid(_) => "ellipsoid".into(),
        Geometry::Cylinder(_) => "cylinder".into(),
        Geometry::Cone(_) => "cone".into(),
        Geometry::Paraboloid(_) => "paraboloid".into(),
        Geometry::Hyperboloid(_) => "hyperboloid".into(),
        Geometry::Quadric(_) => "quadric".into(),
        Geometry::Torus(_) => "torus".into(),
        Geometry::Mesh(m) => format!("mesh of {} triangles", m.primitives().triangle_count()),
        Geometry::Instance(i) => format!("instance of {}", kind(i.shape())),
    }
}

/// The readable hit list of `cam`'s pixels in `scene`.
fn hits_text(scene: &Scene, cam: &Camera) -> String {
    let mut out = String::new();
    let mut per_object = vec![0u32; scene.objects().len()];
    let mut misses = 0;
    // First a picture: the primitive id seen by each pixel, top row first.
    writeln!(out, "primitive ids seen, top row first ('.' a miss, a = 10, b = 11, ...):").unwrap();
    for j in (0..cam.ny).rev() {
        let row: String = (0..cam.nx)
            .map(|i| match scene.intersect(&cam.ray(i, j)) {
                Some(h) => char::from_digit(h.prim, 36).expect("ids below 36"),
                None => '.',
            })
            .collect();
        writeln!(out, "    {row}").unwrap();
    }
    writeln!(out).unwrap();
    writeln!(out, "pixel (i, j), j = 0 the bottom row: primitive, t (4 significant digits), normal (3 decimals)")
        .unwrap();
    for j in (0..cam.ny).rev() {
        for i in 0..cam.nx {
            write!(out, "({i:2}, {j}) ").unwrap();
            match scene.intersect(&cam.ray(i, j)) {
                None => {
                    misses += 1;
                    writeln!(out, "miss").unwrap()
                }
                Some(h) => {
                    let (k, _) = scene.locate(h.prim).expect("a valid id");
                    per_object[k] += 1;
                    let n = h.normal;
                    let comps = [n.x, n.y, n.z].map(|c| format!("{:>6}", stable(c, 3, "normal")));
                    writeln!(
                        out,
                        "prim {:>2} {:<35} t = {:>6}  n = ({}, {}, {})",
                        h.prim,
                        format!("({})", kind(&scene.objects()[k])),
                        t4(h.t),
                        comps[0],
                        comps[1],
                        comps[2]
                    )
                    .unwrap();
                }
            }
        }
    }
    writeln!(out, "hits per object: {per_object:?}, misses: {misses}").unwrap();
    // Every object is seen (the snapshot covers each shape kind).
    assert!(per_object.iter().all(|&n| n > 0), "{per_object:?}");
    out
}

#[test]
fn hits_of_a_camera_grid() {
    insta::assert_snapshot!("hits", hits_text(&scene(), &camera()));
}

/// Two ulps away from zero.
fn two_ulps_up(x: f32) -> f32 {
    f32::from_bits(x.to_bits() + 2)
}

/// The text does not depend on the last bits: moving the camera centre, the view
/// direction or an extent by two ulps (which moves every t and normal by a few ulps,
/// as a different libm or FMA would) leaves it unchanged.
#[test]
fn hits_text_survives_ulp_changes_of_the_camera() {
    let scene = scene();
    let base = hits_text(&scene, &camera());
    let nudges: [fn(&mut Camera); 5] = [
        |c| c.center.x = two_ulps_up(c.center.x),
        |c| c.center.y = two_ulps_up(c.center.y),
        |c| c.center.z = two_ulps_up(c.center.z),
        |c| c.w.z = two_ulps_up(c.w.z),
        |c| c.top = two_ulps_up(c.top),
    ];
    for (k, nudge) in nudges.iter().enumerate() {
        let mut cam = camera();
        nudge(&mut cam);
        assert_eq!(hits_text(&scene, &cam), base, "nudge {k} changed the text");
    }
}

#[test]
fn primitive_id_layout() {
    let scene = scene();
    let mut out = String::new();
    writeln!(out, "{} objects, {} primitive ids", scene.objects().len(), scene.primitive_count()).unwrap();
    for (k, object) in scene.objects().iter().enumerate() {
        let first = scene.first_prim(k);
        let count = object.primitive_count();
        writeln!(out, "object {k}: {:<33} ids {first}..{}", kind(object), first + count).unwrap();
        // Every id of the range locates back to this object.
        for local in 0..count {
            assert_eq!(scene.locate(first + local), Some((k, local)));
        }
    }
    assert_eq!(scene.locate(scene.primitive_count()), None);
    insta::assert_snapshot!("layout", out);
}
