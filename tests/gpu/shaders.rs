//! Structure tests without a GPU: every composed shader (with the generated right-hand
//! side) parses and validates with naga, and the generated code has the promised shape.

use ridesweep::config::load_config;
use ridesweep::gpu::kernels::ComposedShaders;
use ridesweep::gpu::validate::validate_wgsl;
use ridesweep::sim::Scenario;

fn paper() -> Scenario {
    let cfg = load_config(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/configs/paper.toml"
    )))
    .unwrap();
    Scenario::new(cfg).unwrap()
}

#[test]
fn every_composed_shader_validates() {
    let scn = paper();
    let s = ComposedShaders::for_scenario(&scn).unwrap();
    for (label, src, entries) in s.stages() {
        let (module, _) = validate_wgsl(label, src).unwrap_or_else(|e| panic!("{e}"));
        for e in entries {
            assert!(
                module.entry_points.iter().any(|ep| ep.name == e),
                "{label}: entry point {e} missing"
            );
        }
    }
}

#[test]
fn generated_rhs_is_straight_line_and_drops_zero_terms() {
    let scn = paper();
    let s = ComposedShaders::for_scenario(&scn).unwrap();
    let g = &s.generated.rhs;
    let body = &g[g.find("fn model_rhs").unwrap()..g.find("fn state_axpy").unwrap()];
    assert!(!body.contains("for ("), "model_rhs must not loop");
    assert!(!body.contains("loop"), "model_rhs must not loop");
    // The paper has no tyre damping: no velocity difference is formed for the tyres (links 4..8).
    for li in 4..8 {
        assert!(
            !body.contains(&format!("let v{li} ")),
            "tyre link {li} has c = 0: no damper term"
        );
    }
    println!(
        "generated model_rhs: {} flops; RK4 step: {} flops passive, {} active",
        s.generated.rhs_flops, s.generated.step_flops_passive, s.generated.step_flops_active
    );
    // The integrate stage has exactly one loop (time); the ISO stage three sample loops in
    // its front (head, band-aligned blocks, tail: D_w = 4 divides D_b = 8 at 4 kHz), each
    // bounded by the chunk length, and one per level 1 … 6 of the band pyramid.
    for (name, src, want) in [("integrate", &s.integrate, 1), ("iso_eval", &s.iso, 9)] {
        let loops = src.matches("for (").count() + src.matches("loop {").count();
        assert_eq!(loops, want, "{name}: only its time/sample loops may loop");
    }
    // The ISO stage's one loop is the sample loop of the generated `iso_run`: the sections
    // inside it are straight-line.
    let iso = &s.generated.iso;
    assert_eq!(
        iso.matches("for (").count(),
        3,
        "iso_run: head, block, tail loops"
    );
    assert!(!iso.contains("loop {"), "iso_run: no other loop");
    let levels = &s.generated.iso_levels;
    assert_eq!(
        levels.matches("for (").count(),
        6,
        "one loop per level 1 … 6"
    );
}
