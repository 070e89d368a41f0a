//! The config overlay a calibration writes: `base = "<start config>"` and the fitted keys,
//! every changed value on its own line with a comment giving the start value, the scale and
//! the fitted value, and the residuals of the fit in the header. It loads like any config
//! that builds on a base (`config::load`: tables merge key by key, arrays are replaced whole,
//! so `k_body` and `b_body` are written in full).

use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};

use super::fit::Calibration;
use super::groups::{Group, OCCUPANT_GROUPS};
use crate::analysis::biodynamics::BiodynamicsSummary;
use crate::config::ModelConfig;

/// Names of k7..k17 / b7..b17 as the comments print them.
const SEGMENT_LINKS: [&str; 11] = [
    "7 pelvis–seat",
    "8 lumbar spine–pelvis",
    "9 thoracic–lumbar spine",
    "10 neck–thoracic spine",
    "11 head–neck",
    "12 abdomen–pelvis",
    "13 diaphragm–abdomen",
    "14 thorax–diaphragm",
    "15 torso–thorax",
    "16 upper arm–torso",
    "17 lower arm–upper arm",
];

fn group_of(i: usize) -> Group {
    OCCUPANT_GROUPS
        .iter()
        .copied()
        .find(|g| g.body_indices().contains(&i))
        .unwrap_or(Group::Torso)
}

/// `to` relative to the folder `from_dir` (both made absolute against the current folder;
/// `..` where they part).
pub fn relative_path(from_dir: &Path, to: &Path) -> PathBuf {
    let abs = |p: &Path| {
        let p = if p.is_absolute() {
            p.to_path_buf()
        } else {
            std::env::current_dir().unwrap_or_default().join(p)
        };
        let mut out = PathBuf::new();
        for c in p.components() {
            match c {
                Component::ParentDir => {
                    out.pop();
                }
                Component::CurDir => {}
                c => out.push(c),
            }
        }
        out
    };
    let (a, b) = (abs(from_dir), abs(to));
    let (ac, bc): (Vec<_>, Vec<_>) = (a.components().collect(), b.components().collect());
    let common = ac.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..ac.len() {
        out.push("..");
    }
    for c in &bc[common..] {
        out.push(c);
    }
    out
}

/// Fitted-stage residual summary lines (shared by the overlay header and the CLI).
pub fn residual_lines(s: &BiodynamicsSummary) -> Vec<String> {
    let mut out = Vec::new();
    for d in &s.deviations {
        let n = d.points.len() as f64;
        let rms = (d
            .points
            .iter()
            .map(|p| (p.model - p.reference).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
        out.push(format!(
            "{} vs {}: rms Δmodulus {:.4}, worst {:.4} at {:.2} Hz, worst Δphase {:.1}° at {:.2} Hz (1/3-octaves 0.5–20 Hz)",
            d.response, d.reference, rms, d.worst_modulus, d.worst_modulus_at_hz, d.worst_phase_deg, d.worst_phase_at_hz
        ));
    }
    let pk = |p: &Option<crate::analysis::biodynamics::Peak>| {
        p.map_or("none in 0.5–20 Hz".to_string(), |p| {
            format!("{:.3} at {:.2} Hz", p.value, p.freq_hz)
        })
    };
    out.push(format!("STHT peak {}", pk(&s.stht_peak)));
    out.push(format!(
        "normalised apparent mass peak {}",
        pk(&s.normalised_apparent_mass_peak)
    ));
    out.push(format!(
        "floor-to-seat peak {} (target {:.2} at {:.2} Hz)",
        pk(&s.floor_to_seat_peak),
        super::residuals::SEAT_TARGET.1,
        super::residuals::SEAT_TARGET.0
    ));
    out.push(format!(
        "largest occupant/seat static deflection {:.2} cm",
        100.0 * s.max_occupant_seat_deflection_m
    ));
    out
}

/// Everything the overlay needs besides the calibration itself.
pub struct OverlayContext<'a> {
    /// The `base = …` value (path of the start config relative to the overlay's folder).
    pub base: String,
    /// The command that produced it, for the header.
    pub command: String,
    /// Biodynamics of the fitted model.
    pub summary: &'a BiodynamicsSummary,
    /// RK4 step limits of the fitted model (passive, sliding-mode), s.
    pub rk4_limits_s: (f64, f64),
    /// The step the start config uses, s.
    pub start_dt_s: f64,
    /// A new step when the start's is too close to the limit, s.
    pub new_dt_s: Option<f64>,
}

fn num(v: f64) -> String {
    let s = format!("{v:.6e}");
    // Plain decimals read better where they are exact enough.
    let plain = format!("{v:.4}");
    if plain
        .parse::<f64>()
        .is_ok_and(|p| ((p - v) / v).abs() < 1e-5)
        && v.abs() >= 0.1
    {
        let t = plain.trim_end_matches('0');
        if t.ends_with('.') {
            format!("{t}0")
        } else {
            t.to_string()
        }
    } else {
        s
    }
}

/// The overlay text.
pub fn overlay_text(cal: &Calibration, ctx: &OverlayContext) -> String {
    let mut t = String::new();
    let w = &mut t;
    overlay_header(w, cal, ctx);
    let _ = writeln!(w, "\nbase = \"{}\"\n\n[model]", ctx.base);
    let start = if cal.swapped {
        super::groups::swap_k15_k159(&cal.start)
    } else {
        cal.start.clone()
    };
    let m = &cal.fitted;
    link_array(
        w,
        cal,
        ("k_body", 'k', "N/m"),
        (&m.k_body, &start.k_body),
        false,
    );
    link_array(
        w,
        cal,
        ("b_body", 'b', "N·s/m"),
        (&m.b_body, &start.b_body),
        true,
    );
    torso_lines(w, cal, &start);
    cushion_lines(w, cal, ctx, &start);
    if let Some(dt) = ctx.new_dt_s {
        let _ = writeln!(w, "\n[simulation]");
        let _ = writeln!(
            w,
            "dt_s = {dt:e}                # s, RK4 step: the start's {} s is too close to this set's limit {:.4e} s (stiffer links)",
            ctx.start_dt_s,
            ctx.rk4_limits_s.0.min(ctx.rk4_limits_s.1)
        );
    }
    t
}

/// The overlay's comment block: what was fitted to what, by which command, the k15 ↔ k159
/// question, the residuals, the RK4 step limits and the optimiser's terminations.
fn overlay_header(w: &mut String, cal: &Calibration, ctx: &OverlayContext) {
    let _ = writeln!(
        w,
        "# Calibrated occupant (issue 8): the start config's model with one stiffness scale and one"
    );
    let _ = writeln!(
        w,
        "# damping scale per link group fitted to the ISO 5982:2001 mean seat-to-head transmissibility"
    );
    let _ = writeln!(
        w,
        "# and the Fairley & Griffin (1989) mean normalised apparent mass (moduli and phases at the"
    );
    let _ = writeln!(
        w,
        "# 1/3-octave centres 0.5–20 Hz), then the seat cushion to a floor-to-seat peak of 2.0 at 4.25 Hz."
    );
    let _ = writeln!(w, "# Segment masses are Qassem's, unchanged. Written by:");
    let _ = writeln!(w, "#   {}", ctx.command);
    let _ = writeln!(w, "#");
    let _ = writeln!(w, "# k15 ↔ k159: {}", swap_text(cal));
    let _ = writeln!(w, "#");
    let _ = writeln!(w, "# Residuals of the fitted set (linearised model):");
    for l in residual_lines(ctx.summary) {
        let _ = writeln!(w, "#   {l}");
    }
    let _ = writeln!(
        w,
        "# RK4 step limit of this set: {:.4e} s passive, {:.4e} s with the sliding-mode controller",
        ctx.rk4_limits_s.0, ctx.rk4_limits_s.1
    );
    let _ = writeln!(w, "# Optimiser ({} residual evaluations):", cal.evaluations);
    for l in &cal.terminations {
        let _ = writeln!(w, "#   {l}");
    }
}

/// One segment-link array (`k_body` or `b_body`, by `damping`): each fitted value
/// commented with its start value `from`, its group's scale and the stage-1 residual.
fn link_array(
    w: &mut String,
    cal: &Calibration,
    (key, letter, unit): (&str, char, &str),
    (vals, from): (&[f64], &[f64]),
    damping: bool,
) {
    let _ = writeln!(w, "{key} = [");
    for i in 0..vals.len() {
        let g = group_of(i);
        let (ks, cs) = cal.scales.of(g);
        let s = if damping { cs } else { ks };
        let exchanged = if cal.swapped && i == 8 && !damping {
            " (printed k159, exchanged)"
        } else {
            ""
        };
        let _ = writeln!(
            w,
            "  {:<14} # {letter}{}: {} {unit}{exchanged} × {:.4} (group {}) = {:.1} {unit}; stage-1 residual ½‖r‖² = {:.5}",
            format!("{},", num(vals[i])),
            SEGMENT_LINKS[i],
            from[i],
            s,
            g.name(),
            vals[i],
            cal.costs.0
        );
    }
    let _ = writeln!(w, "]");
}

/// The torso–thoracic spine link's `k159` and `b159`, commented like the arrays.
fn torso_lines(w: &mut String, cal: &Calibration, start: &ModelConfig) {
    let m = &cal.fitted;
    let (ks, cs) = cal.scales.of(Group::Torso);
    let _ = writeln!(
        w,
        "k159 = {:<14} # N/m, torso–thoracic spine: {}{} × {:.4} (group torso) = {:.1} N/m; stage-1 residual ½‖r‖² = {:.5}",
        num(m.k159),
        start.k159,
        if cal.swapped {
            " (printed k15, exchanged)"
        } else {
            ""
        },
        ks,
        m.k159,
        cal.costs.0
    );
    let _ = writeln!(
        w,
        "b159 = {:<14} # N·s/m, torso–thoracic spine: {} × {:.4} (group torso) = {:.1} N·s/m; stage-1 residual ½‖r‖² = {:.5}",
        num(m.b159),
        start.b159,
        cs,
        m.b159,
        cal.costs.0
    );
}

/// The seat cushion's `k_seat` and `b_seat`, with the stage-2 residual and the
/// floor-to-seat peak.
fn cushion_lines(w: &mut String, cal: &Calibration, ctx: &OverlayContext, start: &ModelConfig) {
    let m = &cal.fitted;
    let (ks, cs) = cal.scales.of(Group::Cushion);
    let _ = writeln!(
        w,
        "k_seat = {:<12} # N/m, seat cushion k6: {} × {:.4} = {:.1} N/m; stage-2 residual ½‖r‖² = {:.5}, floor-to-seat peak {}",
        num(m.k_seat),
        start.k_seat,
        ks,
        m.k_seat,
        cal.costs.1,
        ctx.summary
            .floor_to_seat_peak
            .map_or("none".into(), |p| format!(
                "{:.3} at {:.2} Hz",
                p.value, p.freq_hz
            ))
    );
    let _ = writeln!(
        w,
        "b_seat = {:<12} # N·s/m, seat cushion b6: {} × {:.4} = {:.1} N·s/m; stage-2 residual ½‖r‖² = {:.5}",
        num(m.b_seat),
        start.b_seat,
        cs,
        m.b_seat,
        cal.costs.1
    );
}

/// How the k15 ↔ k159 question was settled, in words.
pub fn swap_text(cal: &Calibration) -> String {
    let cost = |s: bool| {
        cal.assignments_tried
            .iter()
            .find(|t| t.0 == s)
            .map(|t| format!("{:.5}", t.1))
    };
    match (cost(false), cost(true)) {
        (Some(a), Some(b)) => format!(
            "settled by the fit: as printed the best stage-1 cost ½‖r‖² is {a}, exchanged {b}; kept {}",
            if cal.swapped { "the exchanged assignment" } else { "the printed assignment" }
        ),
        _ => format!(
            "not compared: the fit used the {} assignment only",
            if cal.swapped { "exchanged" } else { "printed" }
        ),
    }
}

/// A step (s) at most 80 % of `limit`, from a short list of round values (2.5e-4 … 1e-5).
pub fn round_step_below(limit: f64) -> f64 {
    const STEPS: [f64; 12] = [
        2.5e-4, 2e-4, 1.6e-4, 1.25e-4, 1e-4, 8e-5, 6.25e-5, 5e-5, 4e-5, 2.5e-5, 2e-5, 1e-5,
    ];
    STEPS
        .iter()
        .copied()
        .find(|&s| s <= 0.8 * limit)
        .unwrap_or(1e-5)
}
