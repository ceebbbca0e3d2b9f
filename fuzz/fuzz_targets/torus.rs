//! Fuzz target `torus`: see `lancer_fuzz_checks::torus` for what it checks.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| lancer_fuzz_checks::torus::check(data));
