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
