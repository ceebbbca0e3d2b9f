//! Fuzz target `rays`: see `lancer_fuzz_checks::rays` for what it checks.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| lancer_fuzz_checks::rays::check(data));
