//! Reflection and refraction at a smooth interface, and how much light each takes.
//!
//! Conventions: directions are unit vectors pointing *along* the light's travel
//! (`incident` arrives at the surface, the results leave it); the normal is unit and
//! may face either side; `n1` is the refractive index on the incident side, `n2` on
//! the far side. Every function decides total internal reflection by the same
//! predicate, [`sin2_transmitted`] > 1, so refract and Fresnel never disagree.

mod fresnel;
mod reflect;
mod refract;

pub use fresnel::{fresnel_dielectric, fresnel_schlick};
pub use reflect::reflect;
pub use refract::{refract, sin2_transmitted, total_internal_reflection};
