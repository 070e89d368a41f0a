//! How close to a rounding midpoint the angles lie where glibc's sin or cos differs from
//! `model::small_angle`'s kernel (issue 20, "glibc's bits" in
//! `results/bench/cpu-lanes-cpufast2.md`): N random angles (half log-uniform over the
//! body angles of a drive, 10⁻⁶–0.05 rad, half uniform over ±SMALL_ANGLE, both signs),
//! and for each disagreement |lo| / gap (gap: hi to its neighbour on lo's side; ½ is the
//! midpoint). Prints the smallest such ratio, how many angles the fallback rule
//! (`MIDPOINT_TIERS`) sends to the library, and whether kernel + fallback equals
//! the library everywhere.
//!
//!   cargo run --release --example sin_cos_midpoints -- [N = 10000000] [SEED = 12]

use rand::{Rng, SeedableRng};
use ridesweep::model::small_angle::{
    body_sin_cos, midpoint_probe_factor, sin_cos_kernel, SMALL_ANGLE, TINY_ANGLE,
};

/// |lo| over the gap from hi to its neighbour on lo's side.
fn ratio(hi: f64, lo: f64) -> f64 {
    let gap = if lo > 0.0 {
        hi.next_up() - hi
    } else {
        hi - hi.next_down()
    };
    lo.abs() / gap
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: u64 = args
        .get(1)
        .map_or(10_000_000, |a| a.parse().expect("N: a count"));
    let seed: u64 = args
        .get(2)
        .map_or(12, |a| a.parse().expect("SEED: an integer"));
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let (mut differ, mut fired, mut wrong, mut kernel_angles) =
        ([0u64; 2], [0u64; 2], 0u64, [0u64; 2]);
    let mut closest = [f64::INFINITY; 2];
    const EDGES: [f64; 6] = [0.0, 0.01, 0.05, 0.1, 0.2, 0.3];
    let mut bin_closest = [f64::INFINITY; 5];
    let mut bin_n = [0u64; 5];
    const TH: [f64; 4] = [0.499, 0.495, 0.48, 0.47];
    let mut bin_fire = [[0u64; 4]; 5];
    for i in 0..n {
        let body = i % 2 == 0;
        let x = if body {
            let m = 10f64.powf(rng.random_range(-6.0..-1.3));
            if i % 4 == 0 {
                m
            } else {
                -m
            }
        } else {
            rng.random_range(-SMALL_ANGLE..SMALL_ANGLE)
        };
        let b = !body as usize;
        let (sr, cr) = x.sin_cos();
        if body_sin_cos(x) != (sr, cr) {
            wrong += 1;
        }
        if x.abs() < TINY_ANGLE {
            continue;
        }
        kernel_angles[b] += 1;
        let k = sin_cos_kernel(x);
        if k.near_midpoint(midpoint_probe_factor(x.abs())) {
            fired[b] += 1;
        }
        let bin = EDGES.iter().rposition(|e| x.abs() >= *e).unwrap().min(4);
        bin_n[bin] += 1;
        let rmax = ratio(k.sin, k.sin_lo).max(ratio(k.cos, k.cos_lo));
        for (t, f) in TH.iter().zip(bin_fire[bin].iter_mut()) {
            if rmax > *t {
                *f += 1;
            }
        }
        for (hi, lo, lib) in [(k.sin, k.sin_lo, sr), (k.cos, k.cos_lo, cr)] {
            if hi != lib {
                differ[b] += 1;
                closest[b] = closest[b].min(ratio(hi, lo));
                bin_closest[bin] = bin_closest[bin].min(ratio(hi, lo));
            }
        }
    }
    for (b, name) in ["body angles 1e-6..0.05 rad", "uniform over ±0.3 rad"]
        .iter()
        .enumerate()
    {
        println!(
            "{name}: {} kernel angles, {} sin/cos values differ from glibc (smallest |lo|/gap \
             among them {:.6}), fallback (MIDPOINT_TIERS) on {} angles ({:.3e} per angle)",
            kernel_angles[b],
            differ[b],
            closest[b],
            fired[b],
            fired[b] as f64 / kernel_angles[b] as f64
        );
    }
    for i in 0..5 {
        println!(
            "|x| in [{}, {}): {} angles, closest {:.6}, fire at {:?}: {:?}",
            EDGES[i],
            EDGES[i + 1],
            bin_n[i],
            bin_closest[i],
            TH,
            bin_fire[i]
        );
    }
    println!("kernel + fallback differs from glibc on {wrong} of {n} angles");
}
