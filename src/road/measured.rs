//! Measured road profiles (profilometer files) as the road an instance drives.
//!
//! A profile is a CSV file of rows `distance_m, left_m[, right_m]` (any uniform or
//! non-uniform spacing; with one elevation column both tracks are that column). Lines
//! starting with `#` are comments; a first row whose cells are not numbers is a header.
//! Each instance drives a stretch of it starting at a seeded random offset (uniform over the
//! positions where the whole drive fits), resampled by linear interpolation onto the road
//! grid that both integrators read. The stretch is shifted so that it starts at height 0
//! (a profile's absolute elevation is arbitrary and the model's positions are deviations
//! from equilibrium), and the simulation's ramp-in brings it up from rest like a
//! synthetic road.

use std::path::{Path, PathBuf};

use super::grid::{grid_len, RoadGrid};
use super::profile::ramp_window;
use super::rng::{hash32, Stream};
use crate::error::{Error, Result};

/// A spacing more than this many times the median spacing is a gap in the measurement
/// (a dropped stretch), refused rather than bridged by a straight line. 10: profilometer
/// files vary their spacing by far less, and a straight line over ten spacings would hide
/// exactly the short waves that excite the wheels.
pub const GAP_FACTOR: f64 = 10.0;

/// Largest distance or elevation magnitude a profile may hold, m.
pub const MAX_ABS_M: f64 = 1e8;

/// The separator a line without commas seems to use (semicolons, tabs), said as a person
/// reads it.
fn other_separator(line: &str) -> Option<&'static str> {
    if line.contains(';') {
        Some("semicolons (`;`)")
    } else if line.contains('\t') {
        Some("tabs")
    } else {
        None
    }
}

/// A measured profile: distances and the elevations of both tracks.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredProfile {
    /// The file it came from.
    pub source: PathBuf,
    /// Distances along the road, m, strictly increasing.
    pub distance: Vec<f64>,
    /// Elevations, m, of the left (0) and right (1) tracks at `distance`.
    pub tracks: [Vec<f64>; 2],
}

fn bad(file: &Path, line: Option<usize>, message: String) -> Error {
    Error::Config {
        file: file.to_path_buf(),
        key: "road.profile".into(),
        line,
        message,
    }
}

/// A row without commas but with another separator (`;`, a tab, spaces) is refused,
/// naming it.
fn check_separator(l: &str, file: &Path, line: usize) -> Result<()> {
    if !l.contains(',') {
        if let Some(found) = other_separator(l) {
            return Err(bad(
                file,
                Some(line),
                format!(
                    "the rows are separated by {found}, not commas: a profile's rows are \
                     comma-separated, distance_m,left_m[,right_m] (`.` as the decimal point)"
                ),
            ));
        }
    }
    Ok(())
}

/// A data row's values (distance, left, right; right 0 where absent), each finite and
/// within ±[`MAX_ABS_M`].
fn row_values(
    cells: &[&str],
    parsed: &[Option<f64>],
    file: &Path,
    line: usize,
) -> Result<[f64; 3]> {
    let mut v = [0.0; 3];
    for (k, (cell, p)) in cells.iter().zip(parsed).enumerate() {
        match p {
            // Beyond 1e8 m no road is that long, nor any elevation that high: such
            // values make the model's results overflow.
            Some(x) if x.is_finite() && x.abs() > MAX_ABS_M => {
                return Err(bad(
                    file,
                    Some(line),
                    format!(
                        "column {}: {cell} m is beyond ±{MAX_ABS_M:e} m (are the values \
                         in m?)",
                        k + 1
                    ),
                ))
            }
            Some(x) if x.is_finite() => v[k] = *x,
            _ => {
                return Err(bad(
                    file,
                    Some(line),
                    format!("column {}: `{cell}` is not a finite number", k + 1),
                ))
            }
        }
    }
    Ok(v)
}

/// Refuses a gap: a step more than [`GAP_FACTOR`] times the median spacing (`lines`: each
/// row's line).
fn check_gaps(distance: &[f64], lines: &[usize], file: &Path) -> Result<()> {
    let mut steps: Vec<f64> = distance.windows(2).map(|w| w[1] - w[0]).collect();
    let all_steps = steps.clone();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    if let Some(j) = all_steps.iter().position(|&s| s > GAP_FACTOR * median) {
        return Err(bad(
            file,
            Some(lines[j + 1]),
            format!(
                "gap: {:.4} m since the previous row, more than {GAP_FACTOR}× the median \
                 spacing {median:.4} m (a missing stretch of measurement)",
                all_steps[j]
            ),
        ));
    }
    Ok(())
}

impl MeasuredProfile {
    /// Reads a profile file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| bad(path, None, format!("cannot read the profile: {e}")))?;
        Self::parse(&text, path)
    }

    /// Parses profile text; `file` names the source in errors (with the line).
    pub fn parse(text: &str, file: &Path) -> Result<Self> {
        let mut distance = Vec::new();
        let mut tracks = [Vec::new(), Vec::new()];
        let mut columns = None;
        let mut lines = Vec::new();
        // A byte-order mark is not part of the first cell (it would be an invisible
        // character in every message about it).
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut first = true;
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let l = raw.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            check_separator(l, file, line)?;
            let cells: Vec<&str> = l.split(',').map(str::trim).collect();
            let parsed: Vec<Option<f64>> = cells.iter().map(|c| c.parse::<f64>().ok()).collect();
            // Only the first row may be a header; a later row of words is an error below.
            let header = first && parsed.iter().all(|v| v.is_none());
            first = false;
            if header {
                continue;
            }
            let n = *columns.get_or_insert(cells.len());
            if !(2..=3).contains(&cells.len()) || cells.len() != n {
                return Err(bad(
                    file,
                    Some(line),
                    format!(
                        "{} columns: expected distance_m, left_m[, right_m] ({} like the first row)",
                        cells.len(),
                        n
                    ),
                ));
            }
            let v = row_values(&cells, &parsed, file, line)?;
            if let Some(&last) = distance.last() {
                if v[0] <= last {
                    return Err(bad(
                        file,
                        Some(line),
                        format!(
                            "distance {} m does not increase (previous row: {last} m)",
                            v[0]
                        ),
                    ));
                }
            }
            distance.push(v[0]);
            tracks[0].push(v[1]);
            tracks[1].push(if n == 3 { v[2] } else { v[1] });
            lines.push(line);
        }
        if distance.len() < 2 {
            return Err(bad(
                file,
                None,
                format!("{} data rows: a profile needs at least 2", distance.len()),
            ));
        }
        check_gaps(&distance, &lines, file)?;
        Ok(MeasuredProfile {
            source: file.to_path_buf(),
            distance,
            tracks,
        })
    }

    /// Covered length, m.
    pub fn length(&self) -> f64 {
        self.distance[self.distance.len() - 1] - self.distance[0]
    }

    /// Elevation (m) of `track` at distance `l` (m) from the profile's first row, by linear
    /// interpolation (held at the ends).
    pub fn height_at(&self, track: usize, l: f64) -> f64 {
        let x = self.distance[0] + l;
        let d = &self.distance;
        let h = &self.tracks[track];
        let j = d.partition_point(|&v| v <= x);
        if j == 0 {
            return h[0];
        }
        if j >= d.len() {
            return h[d.len() - 1];
        }
        let t = (x - d[j - 1]) / (d[j] - d[j - 1]);
        h[j - 1] + t * (h[j] - h[j - 1])
    }

    /// Refuses a drive of `length` m (at `speed` m/s) that the profile cannot hold.
    pub fn check_length(&self, length: f64, speed: f64) -> Result<()> {
        if self.length() < length {
            return Err(bad(
                &self.source,
                None,
                format!(
                    "the profile covers {:.2} m, shorter than the {length:.2} m an instance \
                     at {speed} m/s drives (speed × duration plus the interpolation margin): \
                     use a longer profile, a lower speed or a shorter simulation.duration_s",
                    self.length()
                ),
            ));
        }
        Ok(())
    }

    /// The seeded start offset (m) of a drive of `length` m: uniform over [0, L − length].
    pub fn offset(&self, seed: u32, length: f64) -> f64 {
        let room = (self.length() - length).max(0.0);
        let u = hash32(seed, Stream::ProfileOffset as u32, 0) as f64 / 4_294_967_296.0;
        u * room
    }

    /// The grid of the stretch [offset, offset + length] on spacing dx (m), shifted to start
    /// at 0 and ramped in over `ramp_length` m (0: no ramp).
    pub fn grid(&self, dx: f64, offset: f64, length: f64, ramp_length: f64) -> RoadGrid {
        let n = grid_len(length, dx);
        let track = |t: usize| -> Vec<f64> {
            let h0 = self.height_at(t, offset);
            (0..n)
                .map(|j| {
                    let l = j as f64 * dx;
                    let w = if ramp_length > 0.0 {
                        ramp_window(l, ramp_length)
                    } else {
                        1.0
                    };
                    w * (self.height_at(t, offset + l) - h0)
                })
                .collect()
        };
        RoadGrid {
            dx,
            tracks: [track(0), track(1)],
        }
    }
}
