//! Generates the WGSL right-hand side of the model from its [`ModelDescription`]: one
//! straight-line function with constant indices, the parameters baked in as f32 literals and
//! zero-coefficient terms dropped. The CPU evaluates the same description in
//! `model::rhs`, so the two cannot drift apart; `tests/gpu_rhs.rs` compares them at random
//! states.
//!
//! Straight-line code matters twice: llvmpipe cuts every loop off after 65 535 iterations
//! per invocation (so a loop over links inside the time loop would eat that budget), and on
//! real GPUs constant indices keep the state in registers.
//!
//! Every binary operation is written with spaces around it (` + `, ` - `, ` * `, ` / `) and
//! no literal contains a space, so the flop count of the generated text is the number of
//! those tokens ([`count_flops`]).

use std::fmt::Write;

use crate::iso2631::bands::BAND_SECTIONS;
use crate::iso2631::biquad::SVF_COEFFS;
use crate::iso2631::evaluator::{
    EvaluatorDesign, AA_SECTIONS, COEFF_RUN, SEC_BANDS, SEC_DECIMATORS, SEC_WEIGHTING, SEC_WF,
    STATE_LEN, ST_BANDS, ST_MAX_MS, ST_MS, ST_PEAK, ST_SUM_W2, ST_SUM_W4, ST_SUM_WF2, ST_SUM_X2,
};
use crate::iso2631::octaves::{
    level_bands, level_period, DECIMATOR_SECTIONS, NUM_DECIMATORS, NUM_LEVELS, WF_LEVEL,
};
use crate::iso2631::weighting::WEIGHTING_SECTIONS;
use crate::model::description::{Point, DOF_BOUNCE, DOF_PITCH, DOF_ROLL};
use crate::model::{ModelDescription, N_DOF, N_STATE};
use crate::sim::metrics::CHANNELS;

/// Floating-point operations of `control_forces` in `shaders/shared/controller.wgsl`,
/// counted by hand (σ 12, u 9, distribution 28, clamp 8, totals 17, dû 6); only active
/// instances execute it.
pub const CONTROLLER_FLOPS: usize = 80;

/// Floating-point operations of one `corner_inputs` call (road lookup of four corners:
/// two Catmull–Rom height and slope evaluations of about 14 and 12 operations each, per
/// corner, the position in metres and the √C scaling (4), and the velocity scaling),
/// counted by hand; the ramp-in branch (first ramp length of road only) is not counted.
/// RK4 calls it twice per step.
pub const ROAD_LOOKUP_FLOPS: usize = 4 * (14 + 12 + 2 + 4) + 4;

/// The generated pieces spliced into the stage templates.
#[derive(Clone, Debug)]
pub struct GeneratedWgsl {
    /// Model constants, `RhsOut`, `model_rhs`, `state_axpy`, `state_rk4`, `state_finite`.
    pub rhs: String,
    /// `Partial`, `accumulate`, `add_partial` (the corner accumulators of the integrate stage).
    pub accumulate: String,
    /// `IsoChannel` and the pyramid layout (`iso_eval.wgsl`).
    pub iso_types: String,
    /// `iso_run`: the front of the ISO 2631 evaluator of a channel (steps 1–3 and octave 0 of
    /// the band pyramid).
    pub iso: String,
    /// `iso_levels`: levels 1 … 6 of the band pyramid, one after the other.
    pub iso_levels: String,
    /// Most state values live at once in one ISO invocation (its largest phase: the front or
    /// one level).
    pub iso_max_invocation_states: usize,
    /// `N_CHANNELS`, the number of acceleration channels (`sim::metrics::CHANNELS`), shared by
    /// the integrate and ISO stages.
    pub channels: String,
    /// Flop count of one `model_rhs` evaluation without the controller (sin/cos count 1).
    pub rhs_flops: usize,
    /// Flops of the ISO evaluator per input sample of one channel (averaged over the
    /// decimated paths).
    pub iso_flops_per_channel_sample: usize,
    /// Flop count of one RK4 step of an instance (4 RHS, state updates, road lookups,
    /// accumulation), without the controller.
    pub step_flops_passive: usize,
    /// The same with the sliding-mode controller (4 controller evaluations more).
    pub step_flops_active: usize,
}

/// Number of binary floating-point operations in generated text (see the module doc).
pub fn count_flops(text: &str) -> usize {
    [" + ", " - ", " * ", " / "]
        .iter()
        .map(|op| text.matches(op).count())
        .sum()
}

/// An f32 literal: the shortest decimal that round-trips the f32, with the `f` suffix,
/// parenthesised when negative so it can stand anywhere in an expression.
pub fn lit(v: f64) -> String {
    let f = v as f32;
    let s = format!("{f:?}f");
    if f.is_sign_negative() {
        format!("({s})")
    } else {
        s
    }
}

fn paren(e: &str) -> String {
    if e.contains(' ') {
        format!("({e})")
    } else {
        e.to_string()
    }
}

const ROAD_COMPONENTS: [&str; 4] = ["x", "y", "z", "w"];

/// Which degrees of freedom the GPU state holds relative to a parent.
///
/// The kernel keeps positions in f32, quantised to ε·|x|. For a stiff, light segment a
/// spring force k·(x_i − x_p) formed from two absolute positions carries noise ε·|x|·k/m
/// in the acceleration (thorax: 2.3e-5 m/s² at 1 cm, a few 1e-3 of its rms), which is
/// white and shows up in the high one-third-octave bands. So every degree of freedom whose
/// first link from below is a spring to another degree of freedom (the occupant chain: each
/// segment on its parent, the pelvis on the seat) is stored relative to that parent: state
/// r_i = x_i − x_p, w_i = v_i − v_p, and every link between two such degrees of freedom is
/// formed from the relative states along the chain. Accelerations stay absolute
/// (a_i = g_i / m_i, the channels' signal); dw_i/dt = a_i − a_p. The CPU reference is
/// unchanged: this is a change of the kernel's coordinates only.
#[derive(Clone, Debug)]
struct Chains {
    parent: [Option<usize>; N_DOF],
}

impl Chains {
    fn new(desc: &ModelDescription) -> Self {
        let mut parent = [None; N_DOF];
        for (i, slot) in parent.iter_mut().enumerate() {
            if let Some(l) = desc.links.iter().find(|l| l.upper == Point::Dof(i)) {
                if let Point::Dof(p) = l.lower {
                    *slot = Some(p);
                }
            }
        }
        // Break any cycle (none in this model): a degree of freedom whose chain returns to
        // itself stays absolute.
        for i in 0..N_DOF {
            let mut k = i;
            for _ in 0..N_DOF {
                match parent[k] {
                    Some(p) => k = p,
                    None => break,
                }
            }
            if parent[k].is_some() {
                parent[i] = None;
            }
        }
        Chains { parent }
    }

    /// [i, parent(i), …, root].
    fn chain(&self, i: usize) -> Vec<usize> {
        let mut c = vec![i];
        while let Some(p) = self.parent[*c.last().unwrap_or(&i)] {
            c.push(p);
        }
        c
    }

    /// Sum of the state entries `offset + k` over `ks`, "0.0f" when empty.
    fn sum(ks: &[usize], offset: usize) -> String {
        if ks.is_empty() {
            "0.0f".into()
        } else {
            ks.iter()
                .map(|k| format!("x[{}]", offset + k))
                .collect::<Vec<_>>()
                .join(" + ")
        }
    }

    /// Absolute position (offset 0) or velocity (offset N_DOF) of degree of freedom i.
    fn absolute(&self, i: usize, offset: usize) -> String {
        Self::sum(&self.chain(i), offset)
    }

    /// (x_u − x_l) (offset 0) or (v_u − v_l) (offset N_DOF) of two degrees of freedom, from
    /// the relative states below their lowest common ancestor when they share a root.
    fn difference(&self, u: usize, l: usize, offset: usize) -> Option<String> {
        let (cu, cl) = (self.chain(u), self.chain(l));
        let lca = cu.iter().position(|k| cl.contains(k))?;
        let lca_k = cu[lca];
        let up = &cu[..lca];
        let down = &cl[..cl.iter().position(|&k| k == lca_k).unwrap_or(cl.len())];
        Some(match (up.is_empty(), down.is_empty()) {
            (_, true) => Self::sum(up, offset),
            (true, false) => format!("-({})", Self::sum(down, offset)),
            _ => format!(
                "({}) - ({})",
                Self::sum(up, offset),
                Self::sum(down, offset)
            ),
        })
    }
}

/// Position expression of a point.
fn position(pt: Point, ch: &Chains) -> String {
    match pt {
        Point::Dof(i) => ch.absolute(i, 0),
        Point::Body { p, r } => {
            let mut terms = vec![format!("x[{DOF_BOUNCE}]")];
            if p != 0.0 {
                terms.push(format!("{} * st", lit(p)));
            }
            if r != 0.0 {
                terms.push(format!("{} * sa", lit(r)));
            }
            terms.join(" + ")
        }
        Point::Road { corner } => format!("z.{}", ROAD_COMPONENTS[corner]),
    }
}

/// Velocity expression of a point (`ctv` = cos θ·θ̇, `cav` = cos α·α̇).
fn velocity(pt: Point, ch: &Chains) -> String {
    match pt {
        Point::Dof(i) => ch.absolute(i, N_DOF),
        Point::Body { p, r } => {
            let mut terms = vec![format!("x[{}]", N_DOF + DOF_BOUNCE)];
            if p != 0.0 {
                terms.push(format!("{} * ctv", lit(p)));
            }
            if r != 0.0 {
                terms.push(format!("{} * cav", lit(r)));
            }
            terms.join(" + ")
        }
        Point::Road { corner } => format!("zd.{}", ROAD_COMPONENTS[corner]),
    }
}

/// Generalised-force terms per degree of freedom: (coefficient, variable). For pitch and
/// roll the coefficient is the lever arm; the cos θ / cos α factor is applied once per sum.
type Terms = Vec<Vec<(f64, String)>>;

fn apply_force(pt: Point, sign: f64, var: &str, gen: &mut Terms) {
    match pt {
        Point::Dof(i) => gen[i].push((sign, var.to_string())),
        Point::Body { p, r } => {
            gen[DOF_BOUNCE].push((sign, var.to_string()));
            if p != 0.0 {
                gen[DOF_PITCH].push((sign * p, var.to_string()));
            }
            if r != 0.0 {
                gen[DOF_ROLL].push((sign * r, var.to_string()));
            }
        }
        Point::Road { .. } => {}
    }
}

fn sum_expr(terms: &[(f64, String)]) -> String {
    if terms.is_empty() {
        return "0.0f".into();
    }
    let mut s = String::new();
    for (k, (coef, var)) in terms.iter().enumerate() {
        let neg = *coef < 0.0;
        let mag = coef.abs();
        let term = if mag == 1.0 {
            var.clone()
        } else {
            format!("{} * {var}", lit(mag))
        };
        match (k, neg) {
            (0, false) => s.push_str(&term),
            (0, true) => s.push_str(&format!("-{}", paren(&term))),
            (_, false) => s.push_str(&format!(" + {term}")),
            (_, true) => s.push_str(&format!(" - {term}")),
        }
    }
    s
}

fn state_array(f: impl Fn(usize) -> String) -> String {
    let items: Vec<String> = (0..N_STATE).map(f).collect();
    format!(
        "array<f32, {N_STATE}>(\n        {},\n    )",
        items.join(",\n        ")
    )
}

/// Writes the model constants and `model_rhs` (plus the state helpers).
fn generate_rhs(desc: &ModelDescription) -> (String, String) {
    let mut out = String::new();
    let w = &mut out;
    writeln!(
        w,
        "// ---- generated by src/gpu/codegen.rs from the ModelDescription ----"
    )
    .unwrap();
    let (a, b) = (desc.arms[0].0, -desc.arms[2].0);
    let (c, d) = (-desc.arms[0].1, desc.arms[1].1);
    for (name, v) in [("CTRL_A", a), ("CTRL_B", b), ("CTRL_C", c), ("CTRL_D", d)] {
        writeln!(w, "const {name}: f32 = {};", lit(v)).unwrap();
    }
    for (i, &(p, r)) in desc.arms.iter().enumerate() {
        writeln!(w, "const ARM_P_{i}: f32 = {};", lit(p)).unwrap();
        writeln!(w, "const ARM_R_{i}: f32 = {};", lit(r)).unwrap();
    }
    for i in 0..3 {
        writeln!(w, "const INERTIA_{i}: f32 = {};", lit(desc.inertia[i])).unwrap();
    }
    writeln!(
        w,
        "\n// Derivative and extras of one evaluation (twin of the CPU `rhs` + `RhsExtras`).\n\
         struct RhsOut {{\n    dx: array<f32, {N_STATE}>,   // derivative of the kernel's state (relative chains)\n    acc: array<f32, {N_DOF}>,   // absolute accelerations, m/s² (rad/s²)\n    travel: vec4<f32>,   // m\n    \
         tyre: vec4<f32>,     // N, compression +\n    act: vec4<f32>,      // N\n}}\n"
    )
    .unwrap();

    // The body of model_rhs, kept apart to count its flops.
    let mut body = String::new();
    let bw = &mut body;
    writeln!(bw, "    let st = sin(x[{DOF_PITCH}]);").unwrap();
    writeln!(bw, "    let ct = cos(x[{DOF_PITCH}]);").unwrap();
    writeln!(bw, "    let sa = sin(x[{DOF_ROLL}]);").unwrap();
    writeln!(bw, "    let ca = cos(x[{DOF_ROLL}]);").unwrap();
    writeln!(bw, "    let ctv = ct * x[{}];", N_DOF + DOF_PITCH).unwrap();
    writeln!(bw, "    let cav = ca * x[{}];", N_DOF + DOF_ROLL).unwrap();
    let chains = Chains::new(desc);
    let mut gen: Terms = vec![Vec::new(); N_DOF];
    let mut travel = Vec::new();
    let mut tyre = Vec::new();
    for (li, link) in desc.links.iter().enumerate() {
        let d = match (link.upper, link.lower) {
            (Point::Dof(u), Point::Dof(l)) => chains.difference(u, l, 0),
            _ => None,
        }
        .unwrap_or_else(|| {
            let (zu, zl) = (position(link.upper, &chains), position(link.lower, &chains));
            format!("{} - {}", paren(&zu), paren(&zl))
        });
        writeln!(bw, "    let d{li} = {d}; // {}", link.name).unwrap();
        let mut terms = Vec::new();
        if link.k != 0.0 {
            terms.push(format!("{} * d{li}", lit(link.k)));
        }
        if link.c != 0.0 {
            let v = match (link.upper, link.lower) {
                (Point::Dof(u), Point::Dof(l)) => chains.difference(u, l, N_DOF),
                _ => None,
            }
            .unwrap_or_else(|| {
                let (vu, vl) = (velocity(link.upper, &chains), velocity(link.lower, &chains));
                format!("{} - {}", paren(&vu), paren(&vl))
            });
            writeln!(bw, "    let v{li} = {v};").unwrap();
            terms.push(format!("{} * v{li}", lit(link.c)));
        }
        let f = if terms.is_empty() {
            "0.0f".to_string()
        } else {
            terms.join(" + ")
        };
        writeln!(bw, "    let f{li} = {f};").unwrap();
        let var = format!("f{li}");
        apply_force(link.upper, -1.0, &var, &mut gen);
        apply_force(link.lower, 1.0, &var, &mut gen);
        // Links 0..4 are the suspensions, 4..8 the tyres (description order, as on the CPU).
        if li < 4 {
            travel.push(format!("d{li}"));
        } else if li < 8 {
            tyre.push(format!("f{li}"));
        }
    }
    writeln!(
        bw,
        "    let cf = control_forces(inst, vec3<f32>(x[0], x[1], x[2]), vec3<f32>(x[{}], x[{}], x[{}]), vec3<f32>(x[{}], x[{}], x[{}]));",
        N_DOF,
        N_DOF + 1,
        N_DOF + 2,
        2 * N_DOF,
        2 * N_DOF + 1,
        2 * N_DOF + 2
    )
    .unwrap();
    for (ci, act) in desc.actuators.iter().enumerate() {
        let var = format!("cf.corner.{}", ROAD_COMPONENTS[ci]);
        apply_force(act.body, 1.0, &var, &mut gen);
        gen[act.wheel].push((-1.0, var));
    }
    for (i, terms) in gen.iter().enumerate() {
        let s = sum_expr(terms);
        let g = match i {
            DOF_PITCH => format!("ct * {}", paren(&s)),
            DOF_ROLL => format!("ca * {}", paren(&s)),
            _ => s,
        };
        writeln!(bw, "    let g{i} = {g};").unwrap();
    }
    for i in 0..N_DOF {
        writeln!(bw, "    let a{i} = g{i} * {};", lit(1.0 / desc.inertia[i])).unwrap();
    }
    let dx = state_array(|k| {
        if k < N_DOF {
            format!("x[{}]", N_DOF + k)
        } else if k < 2 * N_DOF {
            let i = k - N_DOF;
            match chains.parent[i] {
                Some(p) => format!("a{i} - a{p}"),
                None => format!("a{i}"),
            }
        } else {
            format!("cf.du_hat[{}]", k - 2 * N_DOF)
        }
    });
    assert_eq!(
        travel.len(),
        4,
        "the model needs four suspension links first"
    );
    assert_eq!(
        tyre.len(),
        4,
        "the model needs four tyre links after the suspensions"
    );
    writeln!(
        bw,
        "    return RhsOut(\n    {dx},\n        array<f32, {N_DOF}>({}),\n        vec4<f32>({}),\n        -vec4<f32>({}),\n        cf.corner,\n    );",
        (0..N_DOF).map(|i| format!("a{i}")).collect::<Vec<_>>().join(", "),
        travel.join(", "),
        tyre.join(", ")
    )
    .unwrap();

    writeln!(
        w,
        "// The model's right-hand side at state x with road heights z (m) and velocities zd\n\
         // (m/s) under the four corners.\n\
         fn model_rhs(x: array<f32, {N_STATE}>, z: vec4<f32>, zd: vec4<f32>, inst: Instance) -> RhsOut {{\n{body}}}\n"
    )
    .unwrap();

    let mut helpers = String::new();
    let hw = &mut helpers;
    writeln!(
        hw,
        "// a + s·b, unrolled.\nfn state_axpy(a: array<f32, {N_STATE}>, b: array<f32, {N_STATE}>, s: f32) -> array<f32, {N_STATE}> {{\n    return {};\n}}\n",
        state_array(|k| format!("a[{k}] + s * b[{k}]"))
    )
    .unwrap();
    writeln!(
        hw,
        "// The RK4 update x + h/6·(k1 + 2 k2 + 2 k3 + k4), unrolled.\nfn state_rk4(x: array<f32, {N_STATE}>, k1: array<f32, {N_STATE}>, k2: array<f32, {N_STATE}>, k3: array<f32, {N_STATE}>, k4: array<f32, {N_STATE}>, h6: f32) -> array<f32, {N_STATE}> {{\n    return {};\n}}\n",
        state_array(|k| format!("x[{k}] + h6 * (k1[{k}] + 2.0f * k2[{k}] + 2.0f * k3[{k}] + k4[{k}])"))
    )
    .unwrap();
    let mut sum: Vec<String> = (0..N_STATE).map(|k| format!("x[{k}]")).collect();
    sum.extend((N_DOF..N_STATE).map(|k| format!("d[{k}]")));
    writeln!(
        hw,
        "// Whether the state and the derivative are finite (a non-finite entry makes the sum so).\n\
         fn state_finite(x: array<f32, {N_STATE}>, d: array<f32, {N_STATE}>) -> bool {{\n    return is_finite_f32({});\n}}\n",
        sum.join(" + ")
    )
    .unwrap();
    let conv = state_array(|k| {
        let i = k % N_DOF;
        match (k < 2 * N_DOF, chains.parent[i]) {
            (true, Some(p)) => format!("x[{k}] - x[{}]", k - i + p),
            _ => format!("x[{k}]"),
        }
    });
    writeln!(
        hw,
        "// The kernel's state (occupant chain relative to its parents) from an absolute one.\n\
         fn state_from_absolute(x: array<f32, {N_STATE}>) -> array<f32, {N_STATE}> {{\n    return {conv};\n}}\n"
    )
    .unwrap();
    out.push_str(&helpers);
    (out, helpers)
}

fn generate_accumulate(desc: &ModelDescription) -> String {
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

/// Whether a section is the pass-through H(z) = 1 (output = input exactly: m0 = 1,
/// m1 = m2 = 0), which the generated code drops.
fn is_pass_through(c: &[f64]) -> bool {
    c[3] == 1.0 && c[4] == 0.0 && c[5] == 0.0
}

/// Writes the WGSL generator of one channel's evaluator: the sections as straight-line code
/// on scalar state locals `st_K` (index K of the `iso2631::evaluator` state layout).
struct IsoWriter<'a> {
    table: &'a [f64],
    dw: u32,
    db: u32,
    /// State indices the code touches (loaded and stored by `iso_run`).
    used: Vec<usize>,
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
    fn front(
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
    fn level0(&mut self, w: &mut String, u: &str, n: &str, on: &str, ind: &str) -> usize {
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
    fn sample(&mut self, w: &mut String, ind: &str) -> (usize, usize, usize) {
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
    fn level(&mut self, w: &mut String, k: usize, ind: &str) -> usize {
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

/// The ISO evaluator of one channel for `design`, as `iso_run(idx, base, first, count,
/// start)`: the channel's state loaded from `iso_channels[idx]` into scalar locals, the
/// chunk's samples fed through the update of the module docs of `iso2631::evaluator`
/// (sections written out with their coefficients as literals, pass-through sections dropped),
/// the state stored back; returns the samples taken. Scalar locals rather than a private
/// array indexed through a pointer: every state is a named value.
///
/// Decimation that saves work on every device: a SIMD implementation (llvmpipe; a GPU warp
/// whose lanes disagree) executes an `if` body under a mask whenever it cannot prove all
/// lanes skip it, so `if (n % D_b == D_b − 1)` would run the 64 band-path sections on every
/// sample. Where D_w divides D_b, the samples are therefore fed in blocks of D_b aligned on
/// band instants, written out straight-line: the weighting path after every D_w-th sample
/// and the band path once, at the block's end, with no run-time test. The chunk's ragged head
/// (up to the first band instant) and tail (a partial block, the final sample, a debug cap)
/// go through the per-sample form. Same operations in the same order as the CPU evaluator.
fn generate_iso(design: &EvaluatorDesign) -> IsoPieces {
    let table = design.coefficient_table_f64();
    let (dw, db) = (design.weighting_decimation(), design.band_decimation());
    let mut g = IsoWriter {
        table: &table,
        dw,
        db,
        used: Vec::new(),
    };
    let blocks = db > 1 && db % dw == 0;
    let ind = "        ";
    let mut body = String::new();
    let w = &mut body;
    // Head: per sample until the next block boundary (n % D_b == 0); without blocks, the
    // whole chunk.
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
    if blocks {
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
    let mut used = std::mem::take(&mut g.used);
    used.extend([ST_MS, ST_SUM_X2, ST_SUM_W2, ST_SUM_W4, ST_MAX_MS, ST_PEAK]);
    used.extend(level_bands(0).map(|b| ST_BANDS + b));
    used.sort_unstable();
    used.dedup();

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
    let types = std::mem::take(&mut s);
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
    for &k in &used {
        writeln!(w, "    var st_{k} = iso_channels[idx].s[{k}];").unwrap();
    }
    writeln!(w, "    var k = 0u;").unwrap();
    w.push_str(&body);
    for &k in &used {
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
    let front_states = used.len();

    // The levels: one entry point each.
    let mut levels = String::new();
    let mut level_flops = 0.0;
    let mut max_states = front_states;
    for k in 1..NUM_LEVELS {
        let mut body = String::new();
        let ticks = g.level(&mut body, k, "            ");
        let mut lu = std::mem::take(&mut g.used);
        for band in level_bands(k) {
            lu.push(ST_BANDS + band);
        }
        if k == WF_LEVEL {
            lu.push(ST_SUM_WF2);
        }
        lu.sort_unstable();
        lu.dedup();
        max_states = max_states.max(lu.len());
        let p = level_period(db, k);
        level_flops += (11 * ticks + 2 * level_bands(k).len()) as f64 / p as f64;
        let w = &mut levels;
        writeln!(
            w,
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
            lu.len(),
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
        for &s in &lu {
            writeln!(w, "    var st_{s} = iso_channels[idx].s[{s}];").unwrap();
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
        for &s in &lu {
            writeln!(w, "    iso_channels[idx].s[{s}] = st_{s};").unwrap();
        }
        writeln!(
            w,
            "    // The samples really taken: a loop cut short leaves the count behind.\n    \
             iso_channels[idx].level_count[{k}] = iso_channels[idx].level_count[{k}] + j;\n}}\n"
        )
        .unwrap();
    }
    // Every level in one invocation, one after the other (each holds only its own states).
    let calls: String = (1..NUM_LEVELS)
        .map(|k| format!("    iso_level_body_{k}(idx, first, end, start);\n"))
        .collect();
    let levels = format!(
        "// The end of the chunk's input indices for the pyramid's levels (test knobs applied).\n\
         fn iso_level_end(i: u32) -> u32 {{\n    \
         return min(min(states[i].chunk_first + states[i].chunk_count, globals.debug_iso_cap), \
         globals.debug_level_cap);\n}}\n\n{levels}\n\
         // Levels 1 … 6 of channel record `idx` (level 0 is the front's), top down.\n\
         fn iso_levels(idx: u32, first: u32, end: u32, start: u32) {{\n{calls}}}\n"
    );
    // Flops per input sample of one channel: a section tick is 11 operations.
    let level0 = (11 * ticks.2 + 2 * level_bands(0).len()) as f64 / db as f64;
    let per_sample = 2
        + 11 * ticks.0
        + (11 * ticks.1 + 8) / dw as usize
        + (level0 + level_flops).round() as usize;
    IsoPieces {
        types,
        front: s,
        levels,
        flops_per_sample: per_sample,
        max_invocation_states: max_states,
    }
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

/// The generated ISO stage (`iso_eval.wgsl`): its types, the front and the pyramid levels.
struct IsoPieces {
    types: String,
    front: String,
    levels: String,
    flops_per_sample: usize,
    max_invocation_states: usize,
}

/// Generates the WGSL pieces for the model `desc` and the ISO evaluator `design`.
pub fn generate(desc: &ModelDescription, design: &EvaluatorDesign) -> GeneratedWgsl {
    let (rhs, helpers) = generate_rhs(desc);
    let accumulate = generate_accumulate(desc);
    let iso = generate_iso(design);
    let iso_flops = iso.flops_per_sample;
    let rhs_body =
        &rhs[rhs.find("fn model_rhs").unwrap_or(0)..rhs.find("// a + s·b").unwrap_or(rhs.len())];
    // sin and cos: one flop each.
    let rhs_flops = count_flops(rhs_body) + 4;
    let axpy = count_flops(&helpers[..helpers.find("fn state_rk4").unwrap_or(0)]);
    let rk4 = count_flops(
        &helpers[helpers.find("fn state_rk4").unwrap_or(0)
            ..helpers.find("fn state_finite").unwrap_or(helpers.len())],
    );
    let finite = 2 * N_STATE - N_DOF - 1;
    // accumulate: 12 corner quantities × 2 (square-add) + 12 max/abs pairs.
    let acc = 2 * 12 + 2 * 12;
    let step_flops_passive = 4 * rhs_flops
        + 3 * axpy
        + rk4
        + 2 * ROAD_LOOKUP_FLOPS
        + finite
        + acc
        + CHANNELS.len() * iso_flops;
    GeneratedWgsl {
        rhs,
        accumulate,
        iso_types: iso.types,
        iso: iso.front,
        iso_levels: iso.levels,
        iso_max_invocation_states: iso.max_invocation_states,
        channels: format!(
            "// Acceleration channels (sim::metrics::CHANNELS).\nconst N_CHANNELS: u32 = {}u;\n",
            CHANNELS.len()
        ),
        rhs_flops,
        iso_flops_per_channel_sample: iso_flops,
        step_flops_passive,
        step_flops_active: step_flops_passive + 4 * CONTROLLER_FLOPS,
    }
}
