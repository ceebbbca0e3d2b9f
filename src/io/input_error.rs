//! Errors that name the input file (and line), and the file-reading wrappers that
//! produce them: every malformed input to the CLI ends in one such line.

use super::{decode_rays, parse_obj};
use crate::{Ray, TriangleMesh};
use std::path::{Path, PathBuf};
use std::string::{String, ToString};

/// A problem with an input file: `FILE:LINE: message` when displayed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InputError {
    /// The file.
    pub file: PathBuf,
    /// 1-based line, where the format has lines.
    pub line: Option<usize>,
    /// What is wrong, one line.
    pub message: String,
}

impl InputError {
    /// An error about `file` with no line.
    pub fn new(file: &Path, message: impl Into<String>) -> InputError {
        InputError { file: file.to_path_buf(), line: None, message: message.into() }
    }

    /// An error about `file` at `line`.
    pub fn at(file: &Path, line: usize, message: impl Into<String>) -> InputError {
        InputError { file: file.to_path_buf(), line: Some(line), message: message.into() }
    }
}

impl core::fmt::Display for InputError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for InputError {}

/// The largest input file the readers accept, 4 GiB (10⁸ rays are 3.2 GB): a
/// larger one is refused before any of it is read, as is anything that is not
/// a regular file (a directory, `/dev/zero`, a pipe), so a wrong path cannot
/// exhaust memory or hang the reader.
pub const MAX_INPUT_BYTES: u64 = 1 << 32;

/// Reads an input file within [`MAX_INPUT_BYTES`]; every failure names the file.
pub fn read_input(path: &Path) -> Result<std::vec::Vec<u8>, InputError> {
    let meta = std::fs::metadata(path).map_err(|e| InputError::new(path, e.to_string()))?;
    if !meta.is_file() {
        return Err(InputError::new(path, "not a regular file"));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(InputError::new(
            path,
            std::format!("{} bytes, over the {MAX_INPUT_BYTES}-byte limit for input files", meta.len()),
        ));
    }
    std::fs::read(path).map_err(|e| InputError::new(path, e.to_string()))
}

fn read(path: &Path) -> Result<std::vec::Vec<u8>, InputError> {
    read_input(path)
}

/// Reads and parses an OBJ file into a mesh.
pub fn load_obj(path: &Path) -> Result<TriangleMesh, InputError> {
    let bytes = read(path)?;
    let obj = parse_obj(&bytes).map_err(|e| InputError::at(path, e.line, e.kind.to_string()))?;
    Ok(obj.into_mesh())
}

/// Reads a ray file.
pub fn read_rays(path: &Path) -> Result<std::vec::Vec<Ray>, InputError> {
    let bytes = read(path)?;
    decode_rays(&bytes).map_err(|e| InputError::new(path, e.to_string()))
}
