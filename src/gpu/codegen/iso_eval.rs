//! The ISO stage's generated pieces (`iso_eval.wgsl`: `#generated iso_types`, `iso`,
//! `iso_levels`) for an [`EvaluatorDesign`]: the channel record type and pyramid layout, the
//! front `iso_run` (steps 1–3 and octave 0 of the band pyramid, fed in head, band-aligned
//! block and tail loops) and one function per pyramid level 1 … 6. The CPU twin of the
//! structure is `iso2631::octaves` (the multirate pyramid) and `iso2631::evaluator`.
//!
//! Decimation that saves work on every device: a SIMD implementation (llvmpipe; a GPU warp
//! whose lanes disagree) executes an `if` body under a mask whenever it cannot prove all
//! lanes skip it, so `if (n % D_b == D_b − 1)` would run the 64 band-path sections on every
//! sample. Where D_w divides D_b, the samples are therefore fed in blocks of D_b aligned on
//! band instants, written out straight-line: the weighting path after every D_w-th sample
//! and the band path once, at the block's end, with no run-time test. The chunk's ragged head
//! (up to the first band instant) and tail (a partial block, the final sample, a debug cap)
//! go through the per-sample form. Same operations in the same order as the CPU evaluator.

use std::fmt::Write;

use super::iso_writer::IsoWriter;
use crate::iso2631::evaluator::{
    EvaluatorDesign, STATE_LEN, ST_BANDS, ST_MAX_MS, ST_MS, ST_PEAK, ST_SUM_W2, ST_SUM_W4,
    ST_SUM_WF2, ST_SUM_X2,
};
use crate::iso2631::octaves::{level_bands, level_period, NUM_DECIMATORS, NUM_LEVELS, WF_LEVEL};

/// The generated ISO stage (`iso_eval.wgsl`): its types, the front and the pyramid levels.
pub(super) struct IsoPieces {
    /// `IsoChannel` and the pyramid layout.
    pub types: String,
    /// `iso_run`.
    pub front: String,
    /// `iso_level_end`, `iso_level_body_1` … `_6`, `iso_levels`.
    pub levels: String,
    /// Flops per input sample of one channel.
    pub flops_per_sample: usize,
    /// Most state values live in one invocation (the front or one level).
    pub max_invocation_states: usize,
}

/// The ISO evaluator of one channel for `design`, as `iso_run(idx, base, first, count,
/// start)`: the channel's state loaded from `iso_channels[idx]` into scalar locals, the
/// chunk's samples fed through the update of the module docs of `iso2631::evaluator`
/// (sections written out with their coefficients as literals, pass-through sections dropped),
/// the state stored back; returns the samples taken. Scalar locals rather than a private
/// array indexed through a pointer: every state is a named value. Then the pyramid's levels.
pub(super) fn generate_iso(design: &EvaluatorDesign) -> IsoPieces {
    let table = design.coefficient_table_f64();
    let (dw, db) = (design.weighting_decimation(), design.band_decimation());
    let mut g = IsoWriter {
        table: &table,
        dw,
        db,
        used: Vec::new(),
    };
    let (body, ticks) = front_loops(&mut g);
    let used = front_states(&mut g);
    let types = iso_types(db);
    let front = iso_run(&body, &used, dw, db);
    let levels = pyramid_levels(&mut g, used.len());
    // Flops per input sample of one channel: a section tick is 11 operations.
    let level0 = (11 * ticks.2 + 2 * level_bands(0).len()) as f64 / db as f64;
    let per_sample = 2
        + 11 * ticks.0
        + (11 * ticks.1 + 8) / dw as usize
        + (level0 + levels.flops).round() as usize;
    IsoPieces {
        types,
        front,
        levels: levels.text,
        flops_per_sample: per_sample,
        max_invocation_states: levels.max_states,
    }
}

/// The body of `iso_run`: the head loop, and where D_w divides D_b the block and tail loops.
/// Returns it and the ticks of one per-sample step (anti-alias, weighting, level 0).
fn front_loops(g: &mut IsoWriter) -> (String, (usize, usize, usize)) {
    let blocks = g.db > 1 && g.db.is_multiple_of(g.dw);
    let mut body = String::new();
    let ticks = head_loop(g, &mut body, blocks);
    if blocks {
        block_loop(g, &mut body);
        tail_loop(g, &mut body);
    }
    (body, ticks)
}

/// Head: per sample until the next block boundary (n % D_b == 0); without blocks, the
/// whole chunk.
fn head_loop(g: &mut IsoWriter, w: &mut String, blocks: bool) -> (usize, usize, usize) {
    let (db, ind) = (g.db, "        ");
    let head_limit = if blocks {
        format!("{db}u")
    } else {
        "globals.chunk_steps + 1u".into()
    };
    let stop_at_block = if blocks {
        format!(" || (k > 0u && (first + k) % {db}u == 0u) || (k == 0u && first % {db}u == 0u)")
    } else {
        String::new()
    };
    writeln!(
        w,
        "    // Head: sample by sample up to the first band-block boundary.\n\
         \x20   for (var it = 0u; it < {head_limit}; it = it + 1u) {{\n\
         \x20       if (k >= count || first + k >= globals.debug_iso_cap{stop_at_block}) {{\n\
         \x20           break;\n\
         \x20       }}\n\
         \x20       {{"
    )
    .unwrap();
    let ticks = g.sample(w, &format!("{ind}    "));
    writeln!(w, "        }}\n        k = k + 1u;\n    }}").unwrap();
    ticks
}

/// Blocks of D_b samples ending on a band instant, straight-line: the weighting path at
/// its instants known at generation time, level 0 once at the block's end.
fn block_loop(g: &mut IsoWriter, w: &mut String) {
    let db = g.db;
    writeln!(
        w,
        "    // Blocks of D_b = {db} samples ending on a band instant, straight-line.\n\
         \x20   for (var it = 0u; it <= globals.chunk_steps / {db}u + 1u; it = it + 1u) {{\n\
         \x20       if (k + {db}u > count || first + k + {db}u > globals.debug_iso_cap) {{\n\
         \x20           break;\n\
         \x20       }}\n\
         \x20       {{"
    )
    .unwrap();
    let ind2 = "            ";
    for j in 0..db {
        writeln!(
            w,
            "{ind2}let x{j} = acc_in[base + k + {j}u];\n{ind2}let on{j} = first + k + {j}u >= start;"
        )
        .unwrap();
        g.front(
            w,
            &format!("x{j}"),
            "",
            &format!("on{j}"),
            &format!("u{j}"),
            Some(j),
            ind2,
        );
    }
    let n_end = format!("(first + k + {}u)", db - 1);
    g.level0(
        w,
        &format!("u{}", db - 1),
        &n_end,
        &format!("on{}", db - 1),
        ind2,
    );
    writeln!(w, "        }}\n        k = k + {db}u;\n    }}").unwrap();
}

/// Tail: the rest of the chunk sample by sample (fewer than D_b samples).
fn tail_loop(g: &mut IsoWriter, w: &mut String) {
    let (db, ind) = (g.db, "        ");
    writeln!(
        w,
        "    // Tail: the rest of the chunk sample by sample (fewer than D_b samples).\n\
         \x20   for (var it = 0u; it < {db}u; it = it + 1u) {{\n\
         \x20       if (k >= count || first + k >= globals.debug_iso_cap) {{\n\
         \x20           break;\n\
         \x20       }}\n\
         \x20       {{"
    )
    .unwrap();
    g.sample(w, &format!("{ind}    "));
    writeln!(w, "        }}\n        k = k + 1u;\n    }}").unwrap();
}

/// The state indices the front touches (those its code used, and the ones `iso_run`
/// always carries), sorted; takes them from `g`.
fn front_states(g: &mut IsoWriter) -> Vec<usize> {
    let mut used = std::mem::take(&mut g.used);
    used.extend([ST_MS, ST_SUM_X2, ST_SUM_W2, ST_SUM_W4, ST_MAX_MS, ST_PEAK]);
    used.extend(level_bands(0).map(|b| ST_BANDS + b));
    used.sort_unstable();
    used.dedup();
    used
}

/// `IsoChannel` and the pyramid layout for band decimation `db`.
fn iso_types(db: u32) -> String {
    let mut s = String::new();
    let w = &mut s;
    writeln!(w, "const ISO_STATE_LEN: u32 = {STATE_LEN}u;").unwrap();
    writeln!(w, "const ISO_LEVELS: u32 = {NUM_LEVELS}u;").unwrap();
    writeln!(
        w,
        "// One channel's evaluator state, the number of samples its front has taken and the\n\
         // samples each level of its band pyramid has taken (the host checks the counts, so an\n\
         // ISO dispatch cut short is caught like an integrate one).\n\
         struct IsoChannel {{\n    s: array<f32, ISO_STATE_LEN>,\n    count: u32,\n    \
         level_count: array<u32, ISO_LEVELS>,\n}}\n"
    )
    .unwrap();
    // The pyramid layout (`iso2631::octaves::PyramidLayout`, chunk_samples = chunk_steps + 1).
    writeln!(
        w,
        "// f32 slots of one channel record of the band pyramid (iso2631::octaves::PyramidLayout):\n\
         // levels 1 … 6 (level 0 never leaves the front), level k capacity\n\
         // (chunk_steps + 1) / (D_b·2^k) + 2.\n\
         fn pyr_capacity(k: u32) -> u32 {{\n    return (globals.chunk_steps + 1u) / ({db}u << k) + 2u;\n}}\n\
         fn pyr_record() -> u32 {{\n    return {};\n}}\n",
        pyr_offset(NUM_LEVELS)
    )
    .unwrap();
    s
}

/// `iso_run` around the front's loops `body`: the states `used` loaded into locals and
/// stored back, level 0's sample count.
fn iso_run(body: &str, used: &[usize], dw: u32, db: u32) -> String {
    let mut s = String::new();
    let w = &mut s;
    writeln!(
        w,
        "// The chunk's samples of channel record `idx` (inputs at acc_in[base + k], sample\n\
         // indices first + k, k < count; metrics from `start`) through the front of its\n\
         // evaluator (D_w = {dw}, D_b = {db}; {} live state values): the weighting path, and the\n\
         // anti-alias output of every band instant into level 0 of the pyramid. Returns the\n\
         // samples taken.\n\
         fn iso_run(idx: u32, base: u32, first: u32, count: u32, start: u32) -> u32 {{",
        used.len()
    )
    .unwrap();
    writeln!(w, "    let pbase = idx * pyr_record();").unwrap();
    for &k in used {
        writeln!(w, "    var st_{k} = iso_channels[idx].s[{k}];").unwrap();
    }
    writeln!(w, "    var k = 0u;").unwrap();
    w.push_str(body);
    for &k in used {
        writeln!(w, "    iso_channels[idx].s[{k}] = st_{k};").unwrap();
    }
    writeln!(
        w,
        "    // Level 0's samples, taken here: the band instants among the samples taken.\n    \
         iso_channels[idx].level_count[0] = iso_channels[idx].level_count[0] + \
         (first + k) / {db}u - first / {db}u;\n    \
         return k;\n}}"
    )
    .unwrap();
    s
}

/// The generated pyramid levels 1 … 6.
struct Levels {
    /// `iso_level_end`, the level functions and `iso_levels`.
    text: String,
    /// Their flops per input sample of one channel.
    flops: f64,
    /// Most live states of one invocation, the front's `front_states` included.
    max_states: usize,
}

/// Levels 1 … 6 of the band pyramid, one function each, called one after the other by
/// `iso_levels` (each holds only its own states).
fn pyramid_levels(g: &mut IsoWriter, front_states: usize) -> Levels {
    let mut levels = String::new();
    let mut level_flops = 0.0;
    let mut max_states = front_states;
    for k in 1..NUM_LEVELS {
        let (text, states, flops) = level_fn(g, k);
        levels.push_str(&text);
        max_states = max_states.max(states);
        level_flops += flops;
    }
    // Every level in one invocation, one after the other (each holds only its own states).
    let calls: String = (1..NUM_LEVELS)
        .map(|k| format!("    iso_level_body_{k}(idx, first, end, start);\n"))
        .collect();
    let text = format!(
        "// The end of the chunk's input indices for the pyramid's levels (test knobs applied).\n\
         fn iso_level_end(i: u32) -> u32 {{\n    \
         return min(min(states[i].chunk_first + states[i].chunk_count, globals.debug_iso_cap), \
         globals.debug_level_cap);\n}}\n\n{levels}\n\
         // Levels 1 … 6 of channel record `idx` (level 0 is the front's), top down.\n\
         fn iso_levels(idx: u32, first: u32, end: u32, start: u32) {{\n{calls}}}\n"
    );
    Levels {
        text,
        flops: level_flops,
        max_states,
    }
}

/// `iso_level_body_k`: level k's samples of the chunk through its bands (and Wf, and
/// decimator k into level k + 1). Returns the text, its live states and its flops per
/// input sample.
fn level_fn(g: &mut IsoWriter, k: usize) -> (String, usize, f64) {
    let mut body = String::new();
    let ticks = g.level(&mut body, k, "            ");
    let lu = level_states(g, k);
    let p = level_period(g.db, k);
    let flops = (11 * ticks + 2 * level_bands(k).len()) as f64 / p as f64;
    let mut out = level_header(k, p, lu.len());
    let w = &mut out;
    for &i in &lu {
        writeln!(w, "    var st_{i} = iso_channels[idx].s[{i}];").unwrap();
    }
    writeln!(
        w,
        "    var j = 0u;\n    \
         for (var it = 0u; it < pyr_capacity({k}u); it = it + 1u) {{\n        \
         if (m_lo + j >= m_hi) {{\n            break;\n        }}\n        {{\n            \
         let m = m_lo + j;\n            \
         var y = pyr[rec + off_in + j];\n            \
         let on = (m + 1u) * {p}u - 1u >= start;"
    )
    .unwrap();
    w.push_str(&body);
    if k < NUM_DECIMATORS {
        writeln!(
            w,
            "            if (m % 2u == 1u) {{\n                \
             pyr[rec + off_out + m / 2u - m_lo / 2u] = y;\n            }}"
        )
        .unwrap();
    }
    writeln!(w, "        }}\n        j = j + 1u;\n    }}").unwrap();
    for &i in &lu {
        writeln!(w, "    iso_channels[idx].s[{i}] = st_{i};").unwrap();
    }
    writeln!(
        w,
        "    // The samples really taken: a loop cut short leaves the count behind.\n    \
         iso_channels[idx].level_count[{k}] = iso_channels[idx].level_count[{k}] + j;\n}}\n"
    )
    .unwrap();
    (out, lu.len(), flops)
}

/// The state indices level k touches (its code's, its bands', Wf's at its level), sorted;
/// takes them from `g`.
fn level_states(g: &mut IsoWriter, k: usize) -> Vec<usize> {
    let mut lu = std::mem::take(&mut g.used);
    for band in level_bands(k) {
        lu.push(ST_BANDS + band);
    }
    if k == WF_LEVEL {
        lu.push(ST_SUM_WF2);
    }
    lu.sort_unstable();
    lu.dedup();
    lu
}

/// The doc comment, signature and index set-up of `iso_level_body_k` (period `p`, `states`
/// live state values).
fn level_header(k: usize, p: u64, states: usize) -> String {
    let mut s = String::new();
    writeln!(
        s,
        "// Level {k} of the band pyramid (octave {k}: bands {:?}, one sample every {p} input\n\
         // samples; {} live state values): the chunk's level-{k} samples of every channel\n\
         // record through their bands{}{}. Input indices first … end − 1.\n\
         fn iso_level_body_{k}(idx: u32, first: u32, end: u32, start: u32) {{\n    \
         // Level samples ⌊first/P⌋ … ⌊end/P⌋ − 1 were produced by this chunk.\n    \
         let m_lo = first / {p}u;\n    \
         let m_hi = end / {p}u;\n    \
         let rec = idx * pyr_record();\n    \
         let off_in = {};\n    \
         let off_out = {};",
        level_bands(k).collect::<Vec<_>>(),
        states,
        if k == WF_LEVEL { " and Wf" } else { "" },
        if k < NUM_DECIMATORS {
            format!(
                ", and through decimator {k}, every second output of which is level {}'s \
                 sample",
                k + 1
            )
        } else {
            String::new()
        },
        pyr_offset(k),
        pyr_offset(k + 1),
    )
    .unwrap();
    s
}

/// WGSL expression of the first slot of level `k` in a pyramid record
/// (`iso2631::octaves::PyramidLayout::offset`), straight-line.
fn pyr_offset(k: usize) -> String {
    if k <= 1 {
        return "0u".into();
    }
    let terms: Vec<String> = (1..k).map(|j| format!("pyr_capacity({j}u)")).collect();
    format!("({})", terms.join(" + "))
}
