//! ISO 8608 road classes: the class letters with their geometric-mean displacement PSD
//! Gd(n0), and the conversion to and from the angular-form C (m³) of the road's PSD
//! S(Ω) = C·Ω^−w. A config's `road.class` and a sweep's `classes` are read through this
//! table, so it is the config layer's; `road::spectrum` (the PSD it parameterises)
//! re-exports it.

use crate::error::{Error, Result};

/// ISO 8608 class letters and their geometric-mean Gd(n0 = 0.1 cycle/m), m³
/// (`shared/spec/iso2631.md`; the lower class limit is the previous class's upper limit).
pub const ISO8608_CLASSES: [(char, f64); 8] = [
    ('A', 16e-6),
    ('B', 64e-6),
    ('C', 256e-6),
    ('D', 1024e-6),
    ('E', 4096e-6),
    ('F', 16384e-6),
    ('G', 65536e-6),
    ('H', 262144e-6),
];

/// The spatial reference frequency of ISO 8608, cycles/m.
pub const ISO8608_N0: f64 = 0.1;

/// C (m³, angular PSD at Ω0 = 1 rad/m) of an ISO 8608 class for waviness w.
///
/// Gd(n) = 2π S(2πn) with S(Ω) = C Ω^−w, so C = Gd(n0) (2π n0)^w / (2π).
pub fn c_from_gd(gd_n0: f64, w: f64) -> f64 {
    gd_n0 * (std::f64::consts::TAU * ISO8608_N0).powf(w) / std::f64::consts::TAU
}

/// Gd(n0) (m³) of an angular-form C (m³) for waviness w: the inverse of [`c_from_gd`].
pub fn gd_from_c(c: f64, w: f64) -> f64 {
    c * std::f64::consts::TAU / (std::f64::consts::TAU * ISO8608_N0).powf(w)
}

/// C of an ISO 8608 class letter (geometric mean of the class).
pub fn c_of_class(class: &str, w: f64) -> Result<f64> {
    let letter = class.trim().to_ascii_uppercase();
    ISO8608_CLASSES
        .iter()
        .find(|(l, _)| letter.len() == 1 && letter.starts_with(*l))
        .map(|&(_, gd)| c_from_gd(gd, w))
        .ok_or_else(|| {
            Error::param(
                "road.class",
                format!("`{class}` is not an ISO 8608 class (expected one of A–H)"),
            )
        })
}

/// The class letter whose range holds Gd(n0) (A below 32e-6, …, H above 131072e-6).
pub fn class_of_gd(gd_n0: f64) -> char {
    let mut letter = 'A';
    for (i, &(l, gd)) in ISO8608_CLASSES.iter().enumerate() {
        if i > 0 && gd_n0 >= gd / 2.0 {
            letter = l;
        }
    }
    letter
}
