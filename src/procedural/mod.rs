//! Procedural geometry: meshes generated from a few parameters, for tests,
//! benchmarks and demos that must not depend on files. One file per generator.

mod icosphere;

pub use icosphere::{ICOSPHERE_MAX_SUBDIVISIONS, icosphere};
