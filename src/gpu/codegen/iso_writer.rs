//! The writer of one channel's ISO 2631 evaluator as straight-line WGSL ([`IsoWriter`]):
//! a filter section per tick with its coefficients as literals, the front's weighting and
//! anti-alias path, and one level of the band pyramid. `iso_eval` arranges what it writes
//! into the stage's loops and entry points.

use std::fmt::Write;

use super::emit::lit;
use crate::iso2631::bands::BAND_SECTIONS;
use crate::iso2631::biquad::SVF_COEFFS;
use crate::iso2631::evaluator::{
    AA_SECTIONS, COEFF_RUN, SEC_BANDS, SEC_DECIMATORS, SEC_WEIGHTING, SEC_WF, ST_BANDS, ST_MAX_MS,
    ST_MS, ST_PEAK, ST_SUM_W2, ST_SUM_W4, ST_SUM_WF2, ST_SUM_X2,
};
use crate::iso2631::octaves::{level_bands, DECIMATOR_SECTIONS, NUM_DECIMATORS, WF_LEVEL};
use crate::iso2631::weighting::WEIGHTING_SECTIONS;

/// Whether a section is the pass-through H(z) = 1 (output = input exactly: m0 = 1,
/// m1 = m2 = 0), which the generated code drops.
fn is_pass_through(c: &[f64]) -> bool {
    c[3] == 1.0 && c[4] == 0.0 && c[5] == 0.0
}

/// Writes the WGSL generator of one channel's evaluator: the sections as straight-line code
/// on scalar state locals `st_K` (index K of the `iso2631::evaluator` state layout).
pub(super) struct IsoWriter<'a> {
    /// The evaluator's coefficient table (`EvaluatorDesign::coefficient_table_f64`).
    pub table: &'a [f64],
    /// D_w, the weighting path's decimation.
    pub dw: u32,
    /// D_b, the band path's decimation.
    pub db: u32,
    /// State indices the code touches (loaded and stored by `iso_run`).
    pub used: Vec<usize>,
}

impl IsoWriter<'_> {
    /// One sample through section `sec` on variable `var` (`Svf::tick`, transcribed
    /// literally: coefficients [g, g + k, h, m0, m1, m2]); false for a dropped pass-through.
    fn tick(&mut self, w: &mut String, var: &str, sec: usize, ind: &str) -> bool {
        let c = &self.table[SVF_COEFFS * sec..SVF_COEFFS * sec + SVF_COEFFS];
        if is_pass_through(c) {
            writeln!(w, "{ind}// section {sec}: pass-through, dropped").unwrap();
            return false;
        }
        let (a, b) = (2 * sec, 2 * sec + 1);
        self.used.extend([a, b]);
        writeln!(
            w,
            "{ind}{{ // section {sec}\n\
             {ind}    let v3 = {var} - st_{b};\n\
             {ind}    let v1 = st_{a} + {h} * (v3 - {gk} * st_{a});\n\
             {ind}    let v2 = st_{b} + {g} * v1;\n\
             {ind}    st_{a} = 2.0 * v1 - st_{a};\n\
             {ind}    st_{b} = 2.0 * v2 - st_{b};\n\
             {ind}    {var} = {m0} * {var} + {m1} * v1 + {m2} * v2;\n\
             {ind}}}",
            g = lit(c[0]),
            gk = lit(c[1]),
            h = lit(c[2]),
            m0 = lit(c[3]),
            m1 = lit(c[4]),
            m2 = lit(c[5]),
        )
        .unwrap();
        true
    }

    /// Steps 1–3 of the update for input `x` (index `n`, flag `on`) into `u` (anti-alias
    /// output). `at`: the sample's position in a band block (weighting instants known at
    /// generation time), or None: decided at run time from n. Returns the ticks
    /// (every sample, at weighting instants).
    #[allow(clippy::too_many_arguments)] // private: each argument is a distinct input
    pub fn front(
        &mut self,
        w: &mut String,
        x: &str,
        n: &str,
        on: &str,
        u: &str,
        at: Option<u32>,
        ind: &str,
    ) -> (usize, usize) {
        let mut t = (0, 0);
        writeln!(
            w,
            "{ind}if ({on}) {{\n{ind}    st_{ST_SUM_X2} = st_{ST_SUM_X2} + {x} * {x};\n{ind}}}"
        )
        .unwrap();
        writeln!(w, "{ind}var {u} = {x};").unwrap();
        for sec in 0..AA_SECTIONS {
            t.0 += self.tick(w, u, sec, ind) as usize;
        }
        let dw = self.dw;
        let inner = format!("{ind}    ");
        match at {
            Some(j) if j % dw != dw - 1 => return t,
            Some(_) => writeln!(w, "{ind}{{\n{inner}var v = {u};").unwrap(),
            None => writeln!(
                w,
                "{ind}if ({n} % {dw}u == {}u) {{\n{inner}var v = {u};",
                dw - 1
            )
            .unwrap(),
        }
        for sec in SEC_WEIGHTING..SEC_WEIGHTING + WEIGHTING_SECTIONS {
            t.1 += self.tick(w, "v", sec, &inner) as usize;
        }
        let run = lit(self.table[COEFF_RUN]);
        writeln!(
            w,
            "{inner}let v2 = v * v;\n\
             {inner}let ms = st_{ST_MS} + {run} * (v2 - st_{ST_MS});\n\
             {inner}st_{ST_MS} = ms;\n\
             {inner}if ({on}) {{\n\
             {inner}    st_{ST_SUM_W2} = st_{ST_SUM_W2} + v2;\n\
             {inner}    st_{ST_SUM_W4} = st_{ST_SUM_W4} + v2 * v2;\n\
             {inner}    st_{ST_MAX_MS} = max(st_{ST_MAX_MS}, ms);\n\
             {inner}    st_{ST_PEAK} = max(st_{ST_PEAK}, abs(v));\n\
             {inner}}}\n{ind}}}"
        )
        .unwrap();
        t
    }

    /// A band instant of the front: the anti-alias output `u` of input index `n` (flag `on`)
    /// is level 0's sample m0 = (n + 1)/D_b − 1, run through octave 0 (straight-line, inside
    /// the front's block: the top octave has the most samples) and decimator 0, whose output
    /// at odd m0 is level 1's sample m0/2, stored in the channel's pyramid record. Returns
    /// the ticks.
    pub fn level0(&mut self, w: &mut String, u: &str, n: &str, on: &str, ind: &str) -> usize {
        let db = self.db;
        let inner = format!("{ind}    ");
        writeln!(w, "{ind}{{\n{inner}var y = {u};\n{inner}let on = {on};").unwrap();
        let t = self.level(w, 0, &inner);
        writeln!(
            w,
            "{inner}if ((({n} + 1u) / {db}u) % 2u == 0u) {{\n\
             {inner}    pyr[pbase + ({n} + 1u) / {} - 1u - first / {}] = y;\n\
             {inner}}}\n{ind}}}",
            2 * db,
            2 * db
        )
        .unwrap();
        t
    }

    /// One sample, every decision at run time (heads and tails of a chunk).
    pub fn sample(&mut self, w: &mut String, ind: &str) -> (usize, usize, usize) {
        writeln!(
            w,
            "{ind}let x = acc_in[base + k];\n{ind}let n = first + k;\n{ind}let on = n >= start;"
        )
        .unwrap();
        let (a, b) = self.front(w, "x", "n", "on", "u", None, ind);
        let db = self.db;
        writeln!(w, "{ind}if (n % {db}u == {}u) {{", db - 1).unwrap();
        let c = self.level0(w, "u", "n", "on", &format!("{ind}    "));
        writeln!(w, "{ind}}}").unwrap();
        (a, b, c)
    }

    /// One level-k sample `y` through octave k's bands (and Wf at its level), accumulated
    /// when `on`; then through decimator k into `y`. Returns the ticks.
    pub fn level(&mut self, w: &mut String, k: usize, ind: &str) -> usize {
        let mut t = 0;
        for band in level_bands(k) {
            writeln!(w, "{ind}var b{band} = y;").unwrap();
            for j in 0..BAND_SECTIONS {
                let sec = SEC_BANDS + BAND_SECTIONS * band + j;
                t += self.tick(w, &format!("b{band}"), sec, ind) as usize;
            }
            let st = ST_BANDS + band;
            writeln!(
                w,
                "{ind}if (on) {{\n{ind}    st_{st} = st_{st} + b{band} * b{band};\n{ind}}}"
            )
            .unwrap();
        }
        if k == WF_LEVEL {
            writeln!(w, "{ind}var f = y;").unwrap();
            for sec in SEC_WF..SEC_WF + WEIGHTING_SECTIONS {
                t += self.tick(w, "f", sec, ind) as usize;
            }
            writeln!(
                w,
                "{ind}if (on) {{\n{ind}    st_{ST_SUM_WF2} = st_{ST_SUM_WF2} + f * f;\n{ind}}}"
            )
            .unwrap();
        }
        if k < NUM_DECIMATORS {
            for j in 0..DECIMATOR_SECTIONS {
                t += self.tick(w, "y", SEC_DECIMATORS + DECIMATOR_SECTIONS * k + j, ind) as usize;
            }
        }
        t
    }
}
