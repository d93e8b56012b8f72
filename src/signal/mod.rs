//! Measurements on sampled results: the harmonics of a waveform ([`fourier`]) and the
//! resonances, anti-resonances and jumps of a frequency-response curve ([`response`]).
//!
//! Pure functions of sampled data: they neither simulate nor write files. The frequency
//! responses (circuit and ideal equations), the comparison of the two, the `fourier` command and
//! the Monte Carlo measures all use them.

pub mod fourier;
pub mod response;
