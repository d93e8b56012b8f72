//! Fuzzes the bounded eigenvalue routine: any square matrix of any f64 bit
//! patterns (NaN, infinities, subnormals, ±0, the extremes) must give Ok or Err
//! within its iteration bound, never a panic or a hang; an Ok answer has n
//! finite values whose non-real ones come in conjugate pairs.
//!
//! Input: the first byte chooses the dimension n = 1 + byte % 64; then
//! 8-byte little-endian chunks fill the matrix column by column (cycling when
//! the input is short; zeros when there are none). A second byte, when
//! present, selects a structure imposed on the matrix (Hessenberg form, a
//! power-of-two scaling) to reach the shapes the simulator passes.

#![no_main]

use libfuzzer_sys::fuzz_target;
use nalgebra::DMatrix;
use resona::linalg::eigenvalues;

fuzz_target!(|data: &[u8]| {
    let Some((&head, rest)) = data.split_first() else {
        return;
    };
    let n = 1 + head as usize % 64;
    let (shape, rest) = rest.split_first().map_or((0, rest), |(&s, r)| (s, r));
    let words: Vec<f64> = rest
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    let mut m = DMatrix::from_fn(n, n, |i, j| {
        if words.is_empty() {
            0.0
        } else {
            words[(j * n + i) % words.len()]
        }
    });
    if shape & 1 == 1 {
        // Upper Hessenberg, as an Arnoldi matrix.
        for j in 0..n {
            for i in j + 2..n {
                m[(i, j)] = 0.0;
            }
        }
    }
    if shape & 2 == 2 {
        let e = (shape >> 2) as i32 * 32 - 1024;
        m *= 2f64.powi(e);
    }
    match eigenvalues(&m) {
        Ok(ev) => {
            assert_eq!(ev.len(), n);
            assert!(ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
            let up = ev.iter().filter(|z| z.im > 0.0).count();
            let down = ev.iter().filter(|z| z.im < 0.0).count();
            assert_eq!(up, down, "unpaired complex eigenvalues");
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
