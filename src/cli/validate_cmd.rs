//! `ridesweep validate CONFIG`: the same instances through the GPU and the f64 CPU path,
//! every per-instance metric compared.
//!
//! Tolerance (default 1e-3 relative): the GPU integrates in f32, whose rounding (2^-24)
//! grows over 10^4 RK4 steps and through the ISO filters to about 1e-5 in rms-type metrics
//! and about 1e-4 in peaks, MSDV and the high bands (measured on the paper config: ≤ 1.1e-4
//! over 256 instances); 1e-3 leaves a margin of about 10. The relative difference is
//! |g − c| / max(|c|, floor) with the floors of `gpu::compare` (channel metrics: 1e-3 × the
//! channel's unweighted rms, because the 50–80 Hz bands of the occupant segments hold only
//! 1e-4–1e-6 of it and sit at the f32 rounding level; other metrics: 1e-9 of their unit).

use super::exit::CheckFailed;
use std::path::{Path, PathBuf};

use crate::config::load_config;
use crate::gpu::backend::GpuOptions;
use crate::gpu::validation::{compare, run_both_overlapped, sample_instances};
use crate::gpu::validation_report::{junit_xml, summary_markdown, ValidationRun};
use crate::sim::{InstanceParams, Scenario};
use crate::sweep::fsio::write_named_file;

/// Compare the GPU with the CPU reference on random instances around a config.
///
/// Exit status: 0 every metric family within the tolerance, 1 a difference beyond it (or
/// an instance that diverged on one path only), 2 a usage or input error. For CI:
/// `--junit FILE` (one test case per metric family) and `--summary FILE` (Markdown);
/// `--instances` and `--duration` set the cost (see docs/ci.md for the cost per instance).
#[derive(clap::Args, Debug)]
pub struct ValidateArgs {
    /// Configuration file (TOML), e.g. configs/paper.toml.
    pub config: PathBuf,
    /// Number of instances (half passive, half sliding-mode), at least 1. The cost grows
    /// linearly with it (docs/ci.md gives the cost per instance on llvmpipe).
    #[arg(long, default_value_t = 200, value_parser = parse_count)]
    pub instances: usize,
    /// Simulated time per instance, s, instead of the config's simulation.duration_s
    /// (shorter is cheaper; it must leave time after the metrics window's start).
    #[arg(long, value_name = "SECONDS", value_parser = parse_positive)]
    pub duration: Option<f64>,
    /// Machine-readable output (`passed`, `instances`, `max_rel_diff`, `adapter`, …).
    #[arg(long)]
    pub json: bool,
    /// Seed of the instance sampling.
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Largest accepted relative difference (a finite number > 0).
    #[arg(long, default_value_t = 1e-3, value_parser = parse_positive)]
    pub tolerance: f64,
    /// Write JUnit XML here: one test case per metric family with its worst relative
    /// difference, the tolerance and the instance that set it (a <failure> beyond the
    /// tolerance). An existing file is replaced only if an earlier validate wrote it.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Write a short Markdown table here (e.g. $GITHUB_STEP_SUMMARY's file). An existing
    /// file is replaced only if an earlier validate wrote it.
    #[arg(long, value_name = "FILE")]
    pub summary: Option<PathBuf>,
    /// Replace an existing --junit or --summary file even if validate did not write it.
    #[arg(long)]
    pub force: bool,
}

fn parse_count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(format!("not a whole number: {e}")),
    }
}

fn parse_positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("not a number: {e}"))?;
    if !v.is_finite() || v <= 0.0 {
        return Err(format!("must be a finite number > 0, got {s}"));
    }
    Ok(v)
}

/// The first bytes of the files validate writes: a file that starts otherwise is not
/// replaced.
const JUNIT_MARK: &str = "<testsuites name=\"ridesweep validate\"";
const SUMMARY_MARK: &str = "### ridesweep validate:";

/// Refuses `path` if it holds something validate did not write (an empty file is free),
/// unless `force` (the user's `--force`); a folder is refused either way.
fn check_replaceable(path: &Path, mark: &str, force: bool) -> anyhow::Result<()> {
    if path.is_dir() {
        anyhow::bail!("{}: is a folder; give a file", path.display());
    }
    if !path.exists() || force {
        return Ok(());
    }
    // A device or FIFO (/dev/null, /dev/stdout) is written as it is, never read (reading
    // /dev/zero would not end) nor replaced.
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        return Ok(());
    }
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let ours = text.trim().is_empty()
        || text
            .lines()
            .take(2)
            .any(|l| l.trim_start().starts_with(mark));
    if !ours {
        anyhow::bail!(
            "{}: exists and was not written by `ridesweep validate`; not overwritten (choose \
             another file, or pass --force to replace it)",
            path.display()
        );
    }
    Ok(())
}

/// Runs the command; [`CheckFailed`] (exit 1) when a difference exceeds the tolerance.
pub fn run(args: &ValidateArgs) -> anyhow::Result<()> {
    super::common::check_instance_count("--instances", args.instances)?;
    check_output_files(args)?;
    let (scn, duration_s) = checked_scenario(args)?;
    let batch = sample_instances(&scn, args.instances, args.seed)?;
    check_window_fits(args, &scn, &batch, duration_s)?;
    // Both paths at once: the CPU path runs while the GPU's pipelines compile.
    let both = run_both_overlapped(&scn, &batch, GpuOptions::default())?;
    let cmp = compare(&both.gpu, &both.cpu)?;
    let (worst, worst_name) = cmp.worst();
    let adapter = both.backend.context().describe();
    let report = ValidationRun {
        config: args.config.display().to_string(),
        batch: &batch,
        steps: scn.steps,
        duration_s,
        tolerance: args.tolerance,
        adapter: adapter.clone(),
        gpu_s: both.gpu_s,
        cpu_s: both.cpu_s,
        cmp: &cmp,
    };
    let passed = report.passed();
    if let Some(p) = &args.junit {
        write_named_file(p, junit_xml(&report)?.as_bytes())?;
    }
    if let Some(p) = &args.summary {
        write_named_file(p, summary_markdown(&report).as_bytes())?;
    }
    if args.json {
        print_json(&report, passed)?;
    } else {
        print_text(&report, passed);
    }
    if !passed {
        return Err(CheckFailed(format!(
            "validation failed: GPU and CPU differ beyond the tolerance: {worst:.3e} ({worst_name}) > {:e}, {} divergence mismatches",
            args.tolerance, cmp.divergence_mismatches
        ))
        .into());
    }
    Ok(())
}

/// The `--junit` and `--summary` files: two different files, each new or ours (or
/// `--force`).
fn check_output_files(args: &ValidateArgs) -> anyhow::Result<()> {
    if let (Some(j), Some(m)) = (&args.junit, &args.summary) {
        if crate::sweep::fsio::same_file(j, m) {
            anyhow::bail!(
                "--junit {} and --summary {} name the same file: one would overwrite the \
                 other; give two files",
                j.display(),
                m.display()
            );
        }
    }
    if let Some(p) = &args.junit {
        check_replaceable(p, JUNIT_MARK, args.force)?;
    }
    if let Some(p) = &args.summary {
        check_replaceable(p, SUMMARY_MARK, args.force)?;
    }
    Ok(())
}

/// The config's scenario, `--duration` applied and checked; with its duration, s.
fn checked_scenario(args: &ValidateArgs) -> anyhow::Result<(Scenario, f64)> {
    let mut cfg = load_config(&args.config)?;
    if let Some(d) = args.duration {
        cfg.simulation.duration_s = d;
        // As a person reads it: 1e300, not 300 digits.
        let shown = crate::config::bounds::show(d);
        crate::config::validate(&cfg).map_err(|e| anyhow::anyhow!("--duration {shown}: {e}"))?;
    }
    let duration_s = cfg.simulation.duration_s;
    let scn = Scenario::new(cfg).map_err(|e| crate::config::load::in_config(&args.config, e))?;
    Ok((scn, duration_s))
}

/// The metrics window starts after the road's ramp and the axle delay, later for the
/// slower sampled speeds: a run that ends before it would judge nothing.
fn check_window_fits(
    args: &ValidateArgs,
    scn: &Scenario,
    batch: &[InstanceParams],
    duration_s: f64,
) -> anyhow::Result<()> {
    let start = batch
        .iter()
        .map(|p| scn.metrics_start(p.speed))
        .fold(0.0, f64::max);
    if start >= duration_s {
        let what = match args.duration {
            Some(d) => format!("--duration {}", crate::config::bounds::show(d)),
            None => format!(
                "simulation.duration_s = {}",
                crate::config::bounds::show(duration_s)
            ),
        };
        anyhow::bail!(
            "{what}: ends before the metrics window starts ({start:.3} s for the slowest \
             sampled speed); give a longer duration"
        );
    }
    Ok(())
}

/// The result as JSON on stdout (`--json`).
fn print_json(report: &ValidationRun, passed: bool) -> anyhow::Result<()> {
    let cmp = report.cmp;
    let (worst, worst_name) = cmp.worst();
    let max: serde_json::Map<String, serde_json::Value> = cmp
        .names
        .iter()
        .zip(&cmp.max_rel_diff)
        .map(|(n, &v)| {
            (
                n.clone(),
                if v.is_finite() {
                    v.into()
                } else {
                    serde_json::Value::Null
                },
            )
        })
        .collect();
    println!(
        "{}",
        serde_json::to_string_pretty(&serde_json::json!({
            "passed": passed,
            "instances": report.batch.len(),
            "steps": report.steps,
            "tolerance": report.tolerance,
            "worst_metric": worst_name,
            "worst_rel_diff": worst,
            "divergence_mismatches": cmp.divergence_mismatches,
            "both_diverged": cmp.both_diverged,
            "max_rel_diff": max,
            "adapter": report.adapter,
            "gpu_s": report.gpu_s,
            "cpu_s": report.cpu_s,
        }))?
    );
    Ok(())
}

/// The result in words on stdout.
fn print_text(report: &ValidationRun, passed: bool) {
    let cmp = report.cmp;
    let (worst, worst_name) = cmp.worst();
    println!("adapter: {}", report.adapter);
    println!(
        "{} instances × {} steps: GPU {:.2} s, CPU {:.2} s (side by side, pipeline builds included)",
        report.batch.len(),
        report.steps,
        report.gpu_s,
        report.cpu_s
    );
    println!("largest relative difference per metric:");
    for (n, v) in cmp.names.iter().zip(&cmp.max_rel_diff) {
        println!("  {n:32} {v:.3e}");
    }
    println!(
        "worst: {worst:.3e} ({worst_name}); tolerance {:e}; divergence mismatches {}",
        report.tolerance, cmp.divergence_mismatches
    );
    println!("{}", if passed { "PASSED" } else { "FAILED" });
}
