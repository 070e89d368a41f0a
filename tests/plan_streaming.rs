//! The plan of a huge sweep is not held in memory: an instance is a function of its index.
//! Planning 10⁷ and 10⁸ instances (every sampling kind) and reading points 0, n/2 and
//! n − 1 keeps the peak of live heap bytes, counted by this binary's global allocator,
//! under 1 MB (the eager plan needed ~1.6 GB for 10⁷). A normal draw outside its
//! parameter's domain in a plan too large to check up front is still an error naming the
//! key and the point when that point is asked for.
//!
//! A test binary of its own, on purpose: its `#[global_allocator]` counts the live bytes
//! of every thread of the process, so a test of another module running in a parallel
//! thread of the same binary would pollute the count (its tests take `ONE_AT_A_TIME`
//! among themselves). Do not move it into a test crate.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use ridesweep::sweep::{load, Plan};

/// System's allocator, counting the live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = LIVE.fetch_add(layout.size(), Ordering::SeqCst) + layout.size();
            PEAK.fetch_max(now, Ordering::SeqCst);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::SeqCst);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size > layout.size() {
                let now = LIVE.fetch_add(new_size - layout.size(), Ordering::SeqCst)
                    + (new_size - layout.size());
                PEAK.fetch_max(now, Ordering::SeqCst);
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::SeqCst);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The tests of this binary measure one at a time (the counters are global).
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// The peak allowed: 1 MB (measured: under 2 kB; the eager plan took ~1.6 GB for 10⁷).
const BUDGET: usize = 1 << 20;

fn config(name: &str, sweep: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ridesweep-plan-streaming-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/paper.toml");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("base = \"{base}\"\n\n{sweep}")).unwrap();
    path
}

/// Plans `sweep`, reads points 0, n/2 and n − 1 and returns (instances, peak live bytes
/// above those before planning).
fn plan_peak(name: &str, sweep: &str) -> (u64, usize) {
    let (cfg, sw) = load(&config(name, sweep), None).unwrap_or_else(|e| panic!("{name}: {e}"));
    let before = LIVE.load(Ordering::SeqCst);
    PEAK.store(before, Ordering::SeqCst);
    let plan = Plan::new(&cfg, &sw).unwrap_or_else(|e| panic!("{name}: {e}"));
    let n = plan.n_points();
    let pts: Vec<_> = [0, n / 2, n - 1]
        .iter()
        .map(|&p| {
            plan.point(p)
                .unwrap_or_else(|e| panic!("{name} point {p}: {e}"))
        })
        .collect();
    // The last instance's parameters, too (what the runner asks for).
    let last = plan.params(&sw, plan.len() - 1).unwrap();
    let peak = PEAK.load(Ordering::SeqCst) - before;
    assert_eq!(last.road_seed, pts[2].road_seed, "{name}");
    assert!(
        pts[0] != pts[1] && pts[1] != pts[2],
        "{name}: distinct points"
    );
    (plan.len(), peak)
}

const PARAMS: &str = "[sweep.params]\nc = { dist = \"log_uniform\", lo = 5e-7, hi = 4e-6 }\nspeed = { dist = \"uniform\", lo = 10.0, hi = 30.0 }\ntau = { dist = \"normal\", mean = 0.1, std = 0.001 }\n";

#[test]
fn ten_million_instances_plan_in_a_few_kilobytes() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    for (sampling, instances, want) in [
        ("random", 10_000_000u64, 10_000_000u64),
        ("latin_hypercube", 10_000_000, 10_000_000),
        ("sobol", 10_000_000, 10_000_000),
        // Base size n: n·(d + 2) = 5 n runs.
        ("saltelli", 2_000_000, 10_000_000),
    ] {
        let sweep = format!(
            "[sweep]\ninstances = {instances}\nseed = 3\nsampling = \"{sampling}\"\n\n{PARAMS}"
        );
        let (len, peak) = plan_peak(sampling, &sweep);
        println!("{sampling}: {len} instances planned, peak {peak} B live");
        assert_eq!(len, want, "{sampling}");
        assert!(peak < BUDGET, "{sampling}: peak {peak} B");
    }
    // A grid of 10⁴ cells × 10³ replicates.
    let grid = "[sweep]\ninstances = 10000000\nseed = 3\nsampling = \"grid\"\n\n[sweep.params]\nc = { dist = \"log_uniform\", lo = 5e-7, hi = 4e-6, levels = 100 }\nspeed = { dist = \"uniform\", lo = 10.0, hi = 30.0, levels = 100 }\n";
    let (len, peak) = plan_peak("grid", grid);
    println!("grid: {len} instances planned, peak {peak} B live");
    assert_eq!(len, 10_000_000);
    assert!(peak < BUDGET, "grid: peak {peak} B");
}

#[test]
fn a_hundred_million_instances_plan_in_a_few_kilobytes() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // 5·10⁷ points × 2 scenarios; and a Saltelli design of 10⁸ runs (n = 2·10⁷, d = 3).
    let two = format!(
        "[sweep]\ninstances = 50000000\nseed = 3\nsampling = \"random\"\n\n{PARAMS}\n\
         [[sweep.scenario]]\nname = \"passive\"\ncontroller = \"passive\"\n\n\
         [[sweep.scenario]]\nname = \"smc\"\ncontroller = \"sliding_mode\"\n"
    );
    let (len, peak) = plan_peak("random_1e8", &two);
    println!("random × 2 scenarios: {len} instances planned, peak {peak} B live");
    assert_eq!(len, 100_000_000);
    assert!(peak < BUDGET, "peak {peak} B");
    let saltelli =
        format!("[sweep]\ninstances = 20000000\nseed = 3\nsampling = \"saltelli\"\n\n{PARAMS}");
    let (len, peak) = plan_peak("saltelli_1e8", &saltelli);
    println!("saltelli: {len} instances planned, peak {peak} B live");
    assert_eq!(len, 100_000_000);
    assert!(peak < BUDGET, "peak {peak} B");
}

#[test]
fn an_invalid_draw_is_an_error_naming_the_key_and_the_point() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    // τ ~ normal(0.01 s, 0.02 s) leaves τ > 0 for about a third of the points.
    let bad = "[sweep.params]\ntau = { dist = \"normal\", mean = 0.01, std = 0.02 }\n";
    // Small: refused when planned.
    let small = format!("[sweep]\ninstances = 100\nseed = 3\nsampling = \"random\"\n\n{bad}");
    let (cfg, sw) = load(&config("bad_small", &small), None).unwrap();
    let e = Plan::new(&cfg, &sw).unwrap_err().to_string();
    assert!(
        e.contains("sweep.params.tau") && e.contains("sample point"),
        "{e}"
    );
    // Huge: planned, and the error comes with the point that is asked for.
    let huge = format!("[sweep]\ninstances = 10000000\nseed = 3\nsampling = \"random\"\n\n{bad}");
    let (cfg, sw) = load(&config("bad_huge", &huge), None).unwrap();
    let plan = Plan::new(&cfg, &sw).expect("too large to check every point up front");
    let bad_point = (0..1000)
        .find(|&p| plan.point(p).is_err())
        .expect("some of 1000 draws leave the domain");
    let e = plan.params(&sw, bad_point as u64).unwrap_err().to_string();
    assert!(
        e.contains("sweep.params.tau") && e.contains(&format!("sample point {bad_point}")),
        "{e}"
    );
}
