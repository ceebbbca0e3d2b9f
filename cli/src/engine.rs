//! What `--accel` names: one of lancer's accelerators, or Embree as a comparison
//! engine (only in a build with the `embree` feature).

use lancer::accel::AccelKind;

/// Which Embree configuration to build (see `embree.rs`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EmbreeMode {
    /// `RTC_SCENE_FLAG_ROBUST`: watertight on edges (etrace's `robust`).
    Robust,
    /// No flags: Möller–Trumbore, faster, leaks on edges (etrace's `fast`).
    Fast,
}

/// The engine that answers the queries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    /// lancer with this accelerator.
    Lancer(AccelKind),
    /// Embree 3 through the FFI of `embree.rs`.
    Embree(EmbreeMode),
}

impl Engine {
    /// The name printed in tables and JSON lines.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Lancer(k) => k.name(),
            Engine::Embree(EmbreeMode::Robust) => "embree",
            Engine::Embree(EmbreeMode::Fast) => "embree-fast",
        }
    }
}

/// Parses an `--accel` name: an accelerator, `auto`, `embree` or `embree-fast`.
pub fn parse_engine(name: &str) -> Result<Engine, String> {
    let embree = match name {
        "embree" => Some(EmbreeMode::Robust),
        "embree-fast" => Some(EmbreeMode::Fast),
        _ => None,
    };
    if let Some(mode) = embree {
        return if cfg!(feature = "embree") {
            Ok(Engine::Embree(mode))
        } else {
            Err(format!("`{name}` needs a lancer built with `--features embree` (links the system's libembree3)"))
        };
    }
    AccelKind::from_name(name).map(Engine::Lancer).ok_or_else(|| {
        let mut names: Vec<&str> = AccelKind::ALL.iter().map(|k| k.name()).chain(["auto"]).collect();
        if cfg!(feature = "embree") {
            names.extend(["embree", "embree-fast"]);
        }
        format!("unknown accelerator `{name}` (expected one of: {})", names.join(", "))
    })
}
