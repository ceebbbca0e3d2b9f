//! Runs one input file through one target's check (debugging a fuzz finding on
//! stable): `cargo run -p lancer-fuzz-checks --example run_one -- TARGET FILE`.

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, target, file] = &args[..] else {
        eprintln!("usage: run_one TARGET FILE");
        std::process::exit(2);
    };
    let t = lancer_fuzz_checks::TARGETS.iter().find(|t| t.name == target).unwrap_or_else(|| {
        eprintln!("unknown target {target}");
        std::process::exit(2)
    });
    let data = std::fs::read(file).unwrap_or_else(|e| {
        eprintln!("{file}: {e}");
        std::process::exit(2)
    });
    (t.check)(&data);
    println!("{target}: {file}: ok");
}
