//! The integrate stage's generated accumulation (`#generated accumulate` in
//! `integrate.wgsl`): the corner quantities' partial sums and peaks, and the channel
//! accelerations stored for the ISO stage (`sim::metrics::CHANNELS`, from the
//! [`ModelDescription`]).

use std::fmt::Write;

use super::emit::{lit, ROAD_COMPONENTS};
use crate::model::ModelDescription;
use crate::sim::metrics::CHANNELS;

/// `Partial`, `accumulate`, `add_partial` and `store_accels` for the model `desc`.
pub(super) fn generate_accumulate(desc: &ModelDescription) -> String {
    let mut s = String::new();
    let w = &mut s;
    writeln!(
        w,
        "// Per-chunk partial sums (added to the persistent totals once per dispatch, which keeps\n\
         // the f32 summation error near (chunk + steps/chunk)·ε instead of steps·ε).\n\
         struct Partial {{\n    corner_sq: array<f32, 12>,\n}}\n"
    )
    .unwrap();
    writeln!(
        w,
        "// One sample of the corner quantities into the partial sums and the peaks.\n\
         fn accumulate(part: ptr<function, Partial>, peak: ptr<function, array<f32, 12>>, r: RhsOut) {{"
    )
    .unwrap();
    for (q, field) in ["travel", "tyre", "act"].iter().enumerate() {
        for (c, comp) in ROAD_COMPONENTS.iter().enumerate() {
            let i = 4 * q + c;
            writeln!(
                w,
                "    let v{i} = r.{field}.{comp};\n    (*part).corner_sq[{i}] = (*part).corner_sq[{i}] + v{i} * v{i};\n    (*peak)[{i}] = max((*peak)[{i}], abs(v{i}));"
            )
            .unwrap();
        }
    }
    writeln!(w, "}}\n").unwrap();
    regime_accumulate(w, desc);
    writeln!(
        w,
        "// The chunk's partial sums into the persistent totals.\n\
         fn add_partial(st: ptr<function, State>, part: ptr<function, Partial>) {{"
    )
    .unwrap();
    for i in 0..12 {
        writeln!(
            w,
            "    (*st).corner_sum_sq[{i}] = (*st).corner_sum_sq[{i}] + (*part).corner_sq[{i}];"
        )
        .unwrap();
    }
    writeln!(w, "}}\n").unwrap();
    writeln!(
        w,
        "// The accelerations of the channels of sim::metrics::CHANNELS, for the ISO stage:\n\
         // channel c of the sample at `base` goes to acc_out[base + c·stride].\n\
         // A channel is a linear combination of DOF accelerations (Channel::terms); a single\n\
         // unit term is stored as is, bit for bit the DOF's acceleration.\n\
         fn store_accels(base: u32, stride: u32, r: RhsOut) {{"
    )
    .unwrap();
    for (c, ch) in CHANNELS.iter().enumerate() {
        let terms = ch.terms(desc);
        let expr = match terms.as_slice() {
            [(dof, w)] if *w == 1.0 => format!("r.acc[{dof}]"),
            _ => terms
                .iter()
                .map(|(dof, w)| format!("r.acc[{dof}] * {}", lit(*w)))
                .collect::<Vec<_>>()
                .join(" + "),
        };
        writeln!(
            w,
            "    acc_out[base + {c}u * stride] = {expr}; // {}",
            ch.name
        )
        .unwrap();
    }
    writeln!(w, "}}").unwrap();
    s
}

/// `accumulate_regime`: the twin of `sim::regime::RegimeAccumulators::push` (lift-offs
/// against the instance's static loads, stop contact against the model's clearances).
fn regime_accumulate(w: &mut String, desc: &ModelDescription) {
    writeln!(
        w,
        "// One sample's lift-off and stop accounting (sim::regime::RegimeAccumulators::push).\n\
         fn accumulate_regime(st: ptr<function, State>, r: RhsOut, inst: Instance) {{"
    )
    .unwrap();
    for (c, comp) in ROAD_COMPONENTS.iter().enumerate() {
        let (n, lift, run, long) = (c, 4 + c, 8 + c, 12 + c);
        writeln!(
            w,
            "    if (inst.tyre_preload[{c}] + r.tyre.{comp} <= 0.0) {{\n\
             \x20       if ((*st).regime_count[{run}] == 0u) {{\n\
             \x20           (*st).regime_count[{lift}] = (*st).regime_count[{lift}] + 1u;\n\
             \x20       }}\n\
             \x20       (*st).regime_count[{n}] = (*st).regime_count[{n}] + 1u;\n\
             \x20       (*st).regime_count[{run}] = (*st).regime_count[{run}] + 1u;\n\
             \x20       (*st).regime_count[{long}] = max((*st).regime_count[{long}], (*st).regime_count[{run}]);\n\
             \x20   }} else {{\n\
             \x20       (*st).regime_count[{run}] = 0u;\n\
             \x20   }}\n\
             \x20   (*st).tyre_min[{c}] = min((*st).tyre_min[{c}], r.tyre.{comp});\n\
             \x20   (*st).travel_min[{c}] = min((*st).travel_min[{c}], r.travel.{comp});\n\
             \x20   (*st).travel_max[{c}] = max((*st).travel_max[{c}], r.travel.{comp});"
        )
        .unwrap();
        if let Some(stops) = &desc.contact.stops {
            let s = stops[c];
            writeln!(
                w,
                "    if (r.travel.{comp} < {} || r.travel.{comp} > {}) {{\n\
                 \x20       (*st).regime_stop[{c}] = (*st).regime_stop[{c}] + 1u;\n\
                 \x20   }}",
                lit(-s.jounce),
                lit(s.rebound)
            )
            .unwrap();
        }
    }
    writeln!(w, "}}\n").unwrap();
}
