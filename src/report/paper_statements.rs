//! The seed paper's exposure-hour statements, the yardstick the paper report and the
//! printed-vs-calibrated hours table both set their results against.

/// The paper's statements (section 5): allowed exposure without symptoms, hours, per
/// segment: (passive, controlled), each (lower, upper).
pub fn paper_hours(segment: &str) -> ((f64, f64), (f64, f64)) {
    const OVER_12: (f64, f64) = (12.0, f64::INFINITY);
    match segment {
        "pelvis" => ((0.0, 4.0), (6.0, 12.0)),
        "lumbar_spine" => ((4.0, 6.0), (6.0, 12.0)),
        "head" | "neck" | "thoracic_spine" | "abdomen" => ((4.0, 6.0), OVER_12),
        _ => ((6.0, 12.0), OVER_12),
    }
}

/// An hours range (a, b) of the paper as a reader sees it: "> a h", "≤ b h" or "a–b h".
pub fn range_text((a, b): (f64, f64)) -> String {
    if b.is_infinite() {
        format!("> {a} h")
    } else if a == 0.0 {
        format!("≤ {b} h")
    } else {
        format!("{a}–{b} h")
    }
}
