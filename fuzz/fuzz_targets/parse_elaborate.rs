//! Fuzzes the netlist reader and elaboration: any bytes must give Ok or Err, never a
//! panic, a hang or unbounded memory. Includes resolve against a directory that does
//! not exist, so the target never reads files.

#![no_main]

use libfuzzer_sys::fuzz_target;
use resona::elaborate::elaborate;
use resona::netlist::{ParseOptions, parse_bytes};

fuzz_target!(|data: &[u8]| {
    let opts = ParseOptions {
        include_dirs: vec!["/nonexistent-resona-fuzz-dir".into()],
    };
    if let Ok(deck) = parse_bytes(data, "fuzz.cir", &opts) {
        match elaborate(&deck) {
            Ok(el) => {
                // Warnings and the circuit must be printable.
                for w in &el.warnings {
                    let _ = w.to_string();
                }
                let _ = el.circuit.size();
            }
            Err(e) => {
                let _ = e.to_string();
            }
        }
    }
});
