//! The invariant checks behind lancer's fuzz targets.
//!
//! Each check takes the raw bytes a fuzzer produced, decodes them into inputs
//! with the [`arbitrary`] crate (NaN, ±∞, subnormals, huge and tiny magnitudes are
//! deliberately over-represented, see [`input`]) and **panics** when an invariant
//! of the kernel does not hold: that is what libFuzzer records as a crash. The
//! same functions run on stable Rust: `tests/replay.rs` replays every committed
//! corpus file under `fuzz/corpus/<target>/` through them, so `cargo test` guards
//! every fuzz finding without nightly.
//!
//! | target | what is checked |
//! |---|---|
//! | `shapes` | every shape (and an `Instance` of it) against arbitrary rays: a miss, or a finite t in (t_min, t_max), unit normals, triangle barycentrics in range, `occluded` = `intersect().is_some()` |
//! | `watertight` | closed meshes with arbitrary vertices, rays aimed at shared edges and vertices: a ray the f64 reference says certainly crosses the patch hits one of its triangles, through every accelerator |
//! | `accel` | every [`AccelKind::ALL`](lancer::accel::AccelKind::ALL) built on arbitrary soups (duplicates, degenerate, coplanar, NaN vertices) answers as brute force |
//! | `optics` | reflect/refract/Fresnel with arbitrary vectors and indices: unit, Snell, TIR agreement, reflectance in [0, 1] |
//! | `roots` | the quadratic and the degree ≤ 4 solver against f64 references |
//! | `obj` | the OBJ reader: errors name a real line, meshes are valid, numbering = tobj's |
//! | `scene` | the TOML scene loader: one-line errors naming file and line; loaded scenes keep the shape contract under every accelerator |
//! | `rays` | ray and hit files: length errors, bit-exact round trips, decoded rays traced under the contract |
//! | `torus` | the torus (quartic, bracketed solver) alone and instanced: the contract, and its documented bound — hit points within 24·E + u·|t|·|d| of the surface, lines dipping deeper into the tube hit |
//! | `whitted` | the Whitted tracer on tiny arbitrary worlds, a few pixels: finite non-negative radiance, depth ≤ max_depth, path weights in [0, 1], rays per sample within the recursion's bound |

pub mod accel;
pub mod contract;
pub mod input;
pub mod obj;
pub mod optics;
pub mod rays;
pub mod roots;
pub mod scene;
pub mod shapes;
pub mod torus;
pub mod watertight;
pub mod whitted;

/// A fuzz target: its name (the `fuzz/fuzz_targets/<name>.rs` file and the
/// `fuzz/corpus/<name>/` directory) and its check.
pub struct Target {
    /// The target's name.
    pub name: &'static str,
    /// Panics on a violated invariant.
    pub check: fn(&[u8]),
}

/// Every fuzz target.
pub const TARGETS: &[Target] = &[
    Target { name: "shapes", check: shapes::check },
    Target { name: "watertight", check: watertight::check },
    Target { name: "accel", check: accel::check },
    Target { name: "optics", check: optics::check },
    Target { name: "roots", check: roots::check },
    Target { name: "obj", check: obj::check },
    Target { name: "scene", check: scene::check },
    Target { name: "rays", check: rays::check },
    Target { name: "torus", check: torus::check },
    Target { name: "whitted", check: whitted::check },
];
