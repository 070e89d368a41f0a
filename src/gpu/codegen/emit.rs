//! The text-level helpers every generator shares: f32 literals, parentheses, unrolled
//! state arrays, and the flop count of generated text.
//!
//! Every binary operation is written with spaces around it (` + `, ` - `, ` * `, ` / `) and
//! no literal contains a space, so the flop count of the generated text is the number of
//! those tokens ([`count_flops`]).

use crate::model::N_STATE;

/// The components of a `vec4<f32>` by corner (the road's and the corner quantities' order).
pub(super) const ROAD_COMPONENTS: [&str; 4] = ["x", "y", "z", "w"];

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

/// `e` parenthesised when it is more than one token, so it can stand as an operand.
pub(super) fn paren(e: &str) -> String {
    if e.contains(' ') {
        format!("({e})")
    } else {
        e.to_string()
    }
}

/// An `array<f32, N_STATE>` constructor with entry k written by `f(k)`, one per line.
pub(super) fn state_array(f: impl Fn(usize) -> String) -> String {
    let items: Vec<String> = (0..N_STATE).map(f).collect();
    format!(
        "array<f32, {N_STATE}>(\n        {},\n    )",
        items.join(",\n        ")
    )
}
