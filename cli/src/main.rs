//! `lancer`: the command-line face of the kernel.
//!
//! Every failure is one line on stderr, `lancer: error: FILE[:LINE]: cause`, and
//! exit status 2 (usage errors too, as clap reports them). Success is status 0;
//! `lancer verify` exits 1 when the engine it scores has a defect.

mod accuracy;
mod bench;
mod compare;
mod demo;
#[cfg(feature = "embree")]
mod embree;
mod engine;
mod error;
mod raygen;
mod render;
mod soft_shadows;
mod trace;
mod verify;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "lancer", version, about = "A ray-tracing geometry kernel: trace, measure, compare")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Trace a ray file against a mesh or scene and write a hit (or occlusion) file.
    Trace(trace::TraceArgs),
    /// Generate a ray file: camera, random, diffuse-bounce or shadow rays for a scene.
    Gen(raygen::GenArgs),
    /// Compare accelerators: build time, memory, Mrays/s per mesh and ray kind.
    Bench(bench::BenchArgs),
    /// Measure every intersection routine and variant against f64 references: errors, false misses, ns/call.
    Accuracy(accuracy::AccuracyArgs),
    /// Render a scene file with the Whitted tracer to an sRGB PNG (parallel tiles, rays/s by kind).
    Render(render::RenderArgs),
    /// Render the built-in demo scene to demo.png, then compare the accelerators on a built-in mesh.
    Demo(demo::DemoArgs),
    /// Soft-shadow benchmark: penumbra RMSE against time per area-light strategy and sample count.
    SoftShadows(soft_shadows::SoftShadowArgs),
    /// Score any engine (a command reading an OBJ and a ray file, writing a hit
    /// file) on adversarial suites with f64 reference answers; exit 1 on a defect.
    Verify(verify::VerifyArgs),
    /// Compare engines' answers to one ray file ray by ray, and judge the rays on
    /// which they disagree by the f64 reference (who is wrong, not only how often).
    Compare(compare::CompareArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Trace(args) => trace::run(&args),
        Command::Gen(args) => raygen::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Accuracy(args) => accuracy::run(&args),
        Command::Render(args) => render::run(&args),
        Command::Demo(args) => demo::run(&args),
        Command::SoftShadows(args) => soft_shadows::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Verify(args) => match verify::run(&args) {
            Ok(true) => return ExitCode::from(verify::EXIT_DEFECTS),
            other => other.map(|_| ()),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lancer: error: {e}");
            ExitCode::from(error::EXIT_FAILURE)
        }
    }
}
