//! A kernel that stops early is caught by the host's step counts: the run is an Err, never
//! a result.

use crate::common::gpu_support;

use gpu_support::*;
use ridesweep::gpu::{GpuBackend, GpuOptions};
use ridesweep::sim::Backend;
use ridesweep::Error;

#[test]
fn kernel_stopping_early_is_an_error() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(0.5));
    let batch = sample_instances(&scn, 4, 1);
    let opts = GpuOptions {
        debug_step_cap: Some(scn.steps as u32 / 2),
        ..GpuOptions::default()
    };
    let r = GpuBackend::new(ctx, opts).run_batch(&scn, &batch, &|_| {});
    match r {
        Err(Error::Gpu(msg)) => {
            println!("caught: {msg}");
            assert!(msg.contains("cut short"), "{msg}");
        }
        other => panic!("a cut-short kernel must be an Error::Gpu, got {other:?}"),
    }
}

/// Runs three paper instances with `opts` (a test knob set) and checks that the run is an
/// `Error::Gpu` whose message contains `needle`.
fn expect_cut_short(opts: GpuOptions, needle: &str) {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(0.5));
    let batch = sample_instances(&scn, 3, 1);
    match GpuBackend::new(ctx, opts).run_batch(&scn, &batch, &|_| {}) {
        Err(Error::Gpu(msg)) => {
            println!("caught: {msg}");
            assert!(msg.contains(needle), "{msg}");
        }
        other => panic!("a cut-short stage must be an Error::Gpu naming `{needle}`, got {other:?}"),
    }
}

#[test]
fn iso_stage_stopping_early_is_an_error() {
    expect_cut_short(
        GpuOptions {
            debug_iso_cap: Some(1500),
            ..GpuOptions::default()
        },
        "ISO stage",
    );
}

/// The band pyramid's levels count their samples too: levels stopped early (the front
/// complete) are an error naming the level.
#[test]
fn band_pyramid_stopping_early_is_an_error() {
    expect_cut_short(
        GpuOptions {
            debug_level_cap: Some(1500),
            ..GpuOptions::default()
        },
        "level 1 of the band pyramid",
    );
}

#[test]
fn dispatch_above_the_loop_limit_is_refused() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(0.5));
    let batch = sample_instances(&scn, 1, 1);
    let opts = GpuOptions {
        steps_per_dispatch: 70_000,
        ..GpuOptions::default()
    };
    let r = GpuBackend::new(ctx, opts).run_batch(&scn, &batch, &|_| {});
    assert!(matches!(r, Err(Error::Gpu(_))), "{r:?}");
}

/// The real thing: a 70 000-step dispatch that llvmpipe cuts off at 65 535 loop iterations
/// (on a driver without the cut-off the run is complete and correct, which passes too).
#[test]
fn driver_loop_cut_off_is_caught() {
    let Some(ctx) = context() else { return };
    let mut cfg = paper_config(17.5); // 70 000 steps of 0.25 ms
    cfg.simulation.speed_mps = 10.0;
    let scn = scenario(cfg);
    let batch = sample_instances(&scn, 1, 1);
    let opts = GpuOptions {
        steps_per_dispatch: 70_000,
        allow_long_dispatch: true,
        ..GpuOptions::default()
    };
    let llvmpipe = ctx.adapter_info.name.contains("llvmpipe");
    let r = GpuBackend::new(ctx, opts).run_batch(&scn, &batch, &|_| {});
    match r {
        Err(Error::Gpu(msg)) => println!("caught: {msg}"),
        Ok(out) => {
            assert!(
                !llvmpipe,
                "llvmpipe cuts loops at 65 535: this run cannot be complete"
            );
            assert_eq!(out[0].steps_taken, scn.steps);
        }
        Err(e) => panic!("{e}"),
    }
}
