//! The CLI's error: one line, naming the file (and line) where there is one.

use lancer::io::InputError;
use std::fmt;
use std::path::Path;

/// Exit status of every failure (bad input, bad usage, I/O).
pub const EXIT_FAILURE: u8 = 2;

/// A failure of a command.
#[derive(Debug)]
pub enum CliError {
    /// Bad input file (or an output file that cannot be written).
    Input(InputError),
    /// Arguments that parse but do not make sense together.
    Usage(String),
    /// An external engine failed or wrote something unreadable (one line).
    Engine(String),
}

impl CliError {
    /// An I/O or other failure concerning `path`.
    pub fn file(path: &Path, message: impl fmt::Display) -> CliError {
        CliError::Input(InputError::new(path, message.to_string()))
    }
}

impl CliError {
    /// A usage error (exit status 2, like clap's).
    pub fn usage(message: impl fmt::Display) -> CliError {
        CliError::Usage(message.to_string())
    }
}

impl From<InputError> for CliError {
    fn from(e: InputError) -> Self {
        CliError::Input(e)
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(e) => write!(f, "{e}"),
            CliError::Usage(m) | CliError::Engine(m) => f.write_str(m),
        }
    }
}
