//! Procedural geometry: meshes generated from a few parameters, for tests,
//! benchmarks and demos that must not depend on files. One file per generator.

mod icosphere;
mod room;
mod soup;
mod torus_knot;

pub use icosphere::{ICOSPHERE_MAX_SUBDIVISIONS, icosphere};
pub use room::small_object_in_room;
pub use soup::triangle_soup;
pub use torus_knot::torus_knot;
