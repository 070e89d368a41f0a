//! `ridesweep simulate CONFIG`: one instance, its time histories to CSV, rms per channel.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;

use crate::analysis::plots::{line_chart, Series};
use crate::config::load_config;
use crate::model::description::{DOF_BOUNCE, DOF_PELVIS, DOF_SEAT};
use crate::model::{DOF_NAMES, N_DOF};
use crate::sim::metrics::FLOOR_CHANNEL;
use crate::sim::road_columns::road_iri;
use crate::sim::{
    integrate_instance, road_grid, ChannelAt, InstanceParams, Sample, Scenario, CHANNELS,
};

use super::common::ControllerChoice;

/// Simulate one instance of a configuration and write its time histories.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Configuration file (TOML), e.g. configs/paper.toml.
    pub config: PathBuf,
    /// Road seed (rs-hash32 seed of the road's random phases).
    #[arg(long, default_value_t = 1)]
    pub seed: u32,
    /// Output folder: `history.csv` and two SVG plots are written there. Created if missing;
    /// a folder holding anything but an earlier `simulate`'s output is refused.
    #[arg(long, default_value = "results/simulate")]
    pub out: PathBuf,
    /// Overwrite the files of a folder that `simulate` did not write (refused otherwise).
    #[arg(long)]
    pub force: bool,
    /// Controller: as in the config, or override it.
    #[arg(long, value_enum, default_value_t = ControllerChoice::Config)]
    pub controller: ControllerChoice,
    /// Write every N-th step only (1 = every step; 0 is refused).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..))]
    pub every: u64,
}

/// The degrees of freedom in `accelerations.svg`, with their curve names.
const PLOT_DOFS: [(&str, usize); 4] = [
    ("body bounce", DOF_BOUNCE),
    ("seat", DOF_SEAT),
    ("pelvis", DOF_PELVIS),
    ("head", DOF_PELVIS + 4),
];

/// What the run gathered besides the CSV rows: the sums for the rms values and the
/// decimated series for the plots.
struct Gathered {
    /// Σ acceleration² per degree of freedom over t ≥ t0.
    sum_sq: Vec<f64>,
    /// Σ acceleration² per channel over t ≥ t0.
    channel_sq: Vec<f64>,
    /// Samples summed.
    n: u64,
    /// Per [`PLOT_DOFS`] entry, (t, acceleration).
    acc_series: Vec<Vec<(f64, f64)>>,
    /// Front and rear driver-side road heights, (t, mm).
    road_series: Vec<Vec<(f64, f64)>>,
}

/// Runs the command.
pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let (scn, p) = checked_instance(args)?;
    crate::sweep::fsio::claim_output_dir(&args.out, "simulate", args.force)?;
    let path = args.out.join("history.csv");
    let tmp = args.out.join(".history.csv.partial");
    let file =
        std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
    let mut guard = crate::sweep::fsio::TempFile::new(&tmp);
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "{}", history_header().join(","))?;
    let gathered = simulate_into(args, &scn, &p, &mut w, &tmp)?;
    w.flush()?;
    drop(w);
    std::fs::rename(&tmp, &path)?;
    guard.keep();
    let (acc_plot, road_plot) = write_plots(args, &p, gathered.acc_series, gathered.road_series)?;
    print_summary(
        args,
        &scn,
        &p,
        (gathered.sum_sq, gathered.channel_sq, gathered.n),
    )?;
    crate::outln!(
        "time histories: {}; plots: {}, {}",
        path.display(),
        acc_plot.display(),
        road_plot.display()
    )?;
    Ok(())
}

/// The config's scenario and base instance (the controller as asked), checked, with the
/// warnings about a short window or a coarse road printed.
fn checked_instance(args: &SimulateArgs) -> anyhow::Result<(Scenario, InstanceParams)> {
    let cfg = load_config(&args.config)?;
    // Errors about a config value (the RK4 step limit, an empty window) name its line.
    let in_config = |e| crate::config::load::in_config(&args.config, e);
    let scn = Scenario::new(cfg).map_err(in_config)?;
    let mut p = scn.base_instance(args.seed).map_err(in_config)?;
    args.controller.apply(&mut p.control);
    scn.check_step(&p.control).map_err(in_config)?;
    scn.check_window(p.speed).map_err(in_config)?;
    if let Some(w) = scn.short_window_warning(p.speed) {
        eprintln!("{w}");
    }
    if let Some(w) = scn.road_resolution_warning(p.speed) {
        eprintln!("{w}");
    }
    Ok((scn, p))
}

/// The CSV header: every column but `t` (s) names its unit, so that `ridesweep iso2631`
/// evaluates the accelerations in m/s² and leaves the rest (m, N, rad/s²) alone.
fn history_header() -> Vec<String> {
    let mut header = vec!["t".to_string()];
    header.extend((1..=4).map(|c| format!("road_{c} [m]")));
    header.extend(DOF_NAMES.iter().enumerate().map(|(d, n)| {
        let unit = if d == 1 || d == 2 { "rad/s^2" } else { "m/s^2" };
        format!("acc_{n} [{unit}]")
    }));
    // The floor beneath the seat (body at the seat mount), the SEAT value's reference.
    header.push(format!("acc_{} [m/s^2]", CHANNELS[FLOOR_CHANNEL].name));
    for (q, unit) in [
        ("travel", "m"),
        ("tyre_force", "N"),
        ("actuator_force", "N"),
    ] {
        header.extend((1..=4).map(|c| format!("{q}_{c} [{unit}]")));
    }
    header
}

/// One CSV row of a sample, in [`history_header`]'s order.
fn history_row(scn: &Scenario, s: &Sample) -> String {
    let floor = CHANNELS[FLOOR_CHANNEL];
    let mut row = format!("{:.6}", s.t);
    for v in s.road.iter() {
        row.push_str(&format!(",{v:.6e}"));
    }
    for d in 0..DOF_NAMES.len() {
        row.push_str(&format!(",{:.6e}", s.accel(d)));
    }
    row.push_str(&format!(",{:.6e}", floor.accel(&scn.model, &s.dx[N_DOF..])));
    for q in [&s.extras.travel, &s.extras.tyre_force, &s.extras.actuator] {
        for v in q.iter() {
            row.push_str(&format!(",{v:.6e}"));
        }
    }
    row
}

/// Integrates the instance, writing every `--every`-th step to `w` (the file `tmp`), and
/// gathers the rms sums and the plots' series.
fn simulate_into(
    args: &SimulateArgs,
    scn: &Scenario,
    p: &InstanceParams,
    w: &mut impl Write,
    tmp: &std::path::Path,
) -> anyhow::Result<Gathered> {
    let grid = road_grid(scn, p);
    let t0 = scn.metrics_start(p.speed);
    let mut sum_sq = vec![0.0; DOF_NAMES.len()];
    let mut channel_sq = vec![0.0; CHANNELS.len()];
    let mut n = 0u64;
    let every = args.every.max(1);
    let mut io_err = None;
    // Decimated series for the plots (about 2000 points each).
    let plot_every = (scn.steps / 2000).max(1);
    let mut acc_series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); PLOT_DOFS.len()];
    let mut road_series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 2];
    integrate_instance(scn, p, &grid, 0, |s| {
        if s.t >= t0 {
            for (d, acc) in sum_sq.iter_mut().enumerate() {
                *acc += s.accel(d).powi(2);
            }
            for (acc, ch) in channel_sq.iter_mut().zip(&CHANNELS) {
                *acc += ch.accel(&scn.model, &s.dx[N_DOF..]).powi(2);
            }
            n += 1;
        }
        if s.step % plot_every == 0 {
            for (series, &(_, dof)) in acc_series.iter_mut().zip(&PLOT_DOFS) {
                series.push((s.t, s.accel(dof)));
            }
            road_series[0].push((s.t, s.road[0] * 1e3));
            road_series[1].push((s.t, s.road[2] * 1e3));
        }
        if s.step % every == 0 && io_err.is_none() {
            if let Err(e) = writeln!(w, "{}", history_row(scn, s)) {
                io_err = Some(e);
            }
        }
    })
    .with_context(|| {
        format!(
            "{}: its instance (seed {})",
            args.config.display(),
            args.seed
        )
    })?;
    if let Some(e) = io_err {
        return Err(e).with_context(|| format!("writing {}", tmp.display()));
    }
    Ok(Gathered {
        sum_sq,
        channel_sq,
        n,
        acc_series,
        road_series,
    })
}

/// Writes `accelerations.svg` and `road.svg`; returns their paths.
fn write_plots(
    args: &SimulateArgs,
    p: &InstanceParams,
    acc_series: Vec<Vec<(f64, f64)>>,
    road_series: Vec<Vec<(f64, f64)>>,
) -> anyhow::Result<(PathBuf, PathBuf)> {
    let acc_plot = args.out.join("accelerations.svg");
    let series: Vec<Series> = PLOT_DOFS
        .iter()
        .zip(acc_series)
        .map(|(&(name, _), points)| Series { name, points })
        .collect();
    crate::sweep::fsio::write_atomic_with(&acc_plot, |tmp| {
        line_chart(
            tmp,
            &format!("Vertical accelerations, road seed {}", p.road_seed),
            "t (s)",
            "acceleration (m/s²)",
            &series,
        )
    })?;
    let road_plot = args.out.join("road.svg");
    let [front, rear]: [Vec<(f64, f64)>; 2] = road_series.try_into().expect("two tracks");
    crate::sweep::fsio::write_atomic_with(&road_plot, |tmp| {
        line_chart(
            tmp,
            "Road under the driver-side wheels",
            "t (s)",
            "height (mm)",
            &[
                Series {
                    name: "front (corner 1)",
                    points: front,
                },
                Series {
                    name: "rear (corner 3)",
                    points: rear,
                },
            ],
        )
    })?;
    Ok((acc_plot, road_plot))
}

/// Prints the instance, the rms per channel (and per degree of freedom that no channel
/// shows) from `(sum_sq, channel_sq, n)`, and the road's IRI.
fn print_summary(
    args: &SimulateArgs,
    scn: &Scenario,
    p: &InstanceParams,
    (sum_sq, channel_sq, n): (Vec<f64>, Vec<f64>, u64),
) -> anyhow::Result<()> {
    let t0 = scn.metrics_start(p.speed);
    crate::outln!(
        "{} — road seed {}, C = {:.4e} m³, V = {} m/s, {} controller, {} steps of {} s",
        args.config.display(),
        p.road_seed,
        p.c,
        p.speed,
        if p.control.active {
            "sliding-mode"
        } else {
            "passive"
        },
        scn.steps,
        scn.dt
    )?;
    crate::outln!("rms over t ≥ {t0:.3} s ({n} samples):")?;
    for (ch, sq) in CHANNELS.iter().zip(&channel_sq) {
        crate::outln!(
            "  {:<16} {:>12.5} m/s²",
            ch.name,
            (sq / n.max(1) as f64).sqrt()
        )?;
    }
    for (d, name) in DOF_NAMES.iter().enumerate() {
        if !CHANNELS.iter().any(|c| c.at == ChannelAt::Dof(d)) {
            let unit = if d == 1 || d == 2 { "rad/s²" } else { "m/s²" };
            crate::outln!(
                "  {name:<16} {:>12.5} {unit}",
                (sum_sq[d] / n.max(1) as f64).sqrt()
            )?;
        }
    }
    let [iri_l, iri_r] = road_iri(scn, p);
    crate::outln!(
        "road: IRI {iri_l:.3} m/km (left track), {iri_r:.3} m/km (right track) over the {:.1} m \
         driven (golden car at 80 km/h, 250 mm moving average)",
        p.speed * scn.steps as f64 * scn.dt
    )?;
    Ok(())
}
