//! The interchange formats of design.md (ray, hit and occlusion files) and the OBJ
//! mesh reader whose triangle numbering they rely on.
//!
//! Parsing works on byte slices and `&str` so it is available without `std`; the
//! file-reading wrappers (and [`InputError`], which names the file) need `std`.

mod hit_file;
#[cfg(feature = "std")]
mod input_error;
mod obj;
mod ray_file;

pub use hit_file::{HIT_RECORD_BYTES, HitRecord, decode_hits, decode_occlusion, encode_hits, encode_occlusion};
#[cfg(feature = "std")]
pub use input_error::{InputError, MAX_INPUT_BYTES, load_obj, read_input, read_rays};
pub use obj::{ObjError, ObjErrorKind, ObjMesh, parse_obj};
pub use ray_file::{RAY_RECORD_BYTES, RayFileError, decode_rays, encode_rays};
