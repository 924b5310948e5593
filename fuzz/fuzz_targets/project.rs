#![no_main]
//! Fuzz target `project`: see `hvcmm_fuzz` (fuzz/src/lib.rs) for the properties checked.

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    hvcmm_fuzz::project_text(data);
});
