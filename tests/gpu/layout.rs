//! The `#[repr(C)]` structs match the layouts naga computes for their WGSL twins.

use std::mem::{offset_of, size_of};

use ridesweep::gpu::layout::{GpuGlobals, GpuHarmonic, GpuInstance, GpuRoad, GpuState};
use ridesweep::gpu::shader_source::file;

/// (size, [(field, offset)]) of the WGSL struct `name` in `shared/types.wgsl`.
fn wgsl_layout(name: &str) -> (u32, Vec<(String, u32)>) {
    let module = naga::front::wgsl::parse_str(file("shared/types.wgsl").unwrap()).unwrap();
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (h, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no WGSL struct {name}"));
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => {
            assert_eq!(*span, layouter[h].size);
            (
                *span,
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
            )
        }
        _ => panic!("{name} is not a struct"),
    }
}

macro_rules! check {
    ($wgsl:literal, $rust:ty, [$($field:ident),* $(,)?]) => {{
        let (size, members) = wgsl_layout($wgsl);
        assert_eq!(size as usize, size_of::<$rust>(), "{} size", $wgsl);
        let rust: Vec<(&str, usize)> = vec![$((stringify!($field), offset_of!($rust, $field))),*];
        assert_eq!(members.len(), rust.len(), "{} field count", $wgsl);
        for ((wn, wo), (rn, ro)) in members.iter().zip(&rust) {
            assert_eq!(wn, rn, "{} field order", $wgsl);
            assert_eq!(*wo as usize, *ro, "{}.{} offset", $wgsl, wn);
        }
        println!("{}: {} bytes, {} fields match", $wgsl, size, rust.len());
    }};
}

#[test]
fn pod_structs_match_wgsl() {
    check!(
        "Globals",
        GpuGlobals,
        [
            n_instances,
            steps,
            chunk_steps,
            debug_step_cap,
            dt,
            half_dt,
            dt_over_6,
            grid_stride,
            wheelbase_int,
            wheelbase_frac,
            n_harmonics,
            identical_tracks,
            h1_fixed,
            h1_phase0,
            h1_amp_unit,
            dx,
            h1_inc,
            debug_iso_cap,
            n_roads,
            debug_level_cap,
        ]
    );
    check!("Harmonic", GpuHarmonic, [inc, amp]);
    check!("Road", GpuRoad, [seed, grid_len]);
    check!(
        "Instance",
        GpuInstance,
        [
            seed,
            ctrl_on,
            grid_len,
            start_index,
            pos_int,
            pos_frac,
            sqrt_c,
            ramp_len,
            speed_over_dx,
            road_row,
            gamma,
            alpha,
            x_ref,
            v_ref,
            inv_tau,
            force_limit,
            k_susp_scale,
            b_susp_scale,
            k_seat_scale,
            b_seat_scale,
            tyre_preload,
        ]
    );
    check!(
        "State",
        GpuState,
        [
            x,
            steps_done,
            samples_done,
            diverged_at,
            chunk_first,
            chunk_count,
            corner_sum_sq,
            corner_peak,
            regime_count,
            regime_stop,
            tyre_min,
            travel_min,
            travel_max,
        ]
    );
}
