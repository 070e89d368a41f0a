//! Which regime an instance ran in (`shared/spec/contact.md`): per corner how long and how
//! often the wheel left the road (total tyre load F_s + f ≤ 0, the static load F_s from the
//! static solve of the instance's own car), the smallest total load, the dynamic load
//! coefficient, and the time spent on a bump stop. Counted in both tyre modes: with a linear
//! tyre, how often it *would* have pulled the wheel onto the road.
//!
//! Every backend streams the same [`RegimeAccumulators`] over the metrics window (the scalar
//! evaluator here, the lanes in `sim::lanes::evaluate`, the shaders in the generated
//! `accumulate`), and [`regime_columns`] turns them into the same columns.

use crate::model::Stops;

/// Per-corner contact columns, in [`regime_column_names`] order (per corner `{name}_{c}`).
pub const CORNER_REGIME: [&str; 8] = [
    "tyre_load_{c}.static",   // static wheel load F_s, N
    "tyre_force_{c}.dlc",     // dynamic load coefficient rms(f)/F_s, -
    "tyre_load_{c}.min",      // smallest total tyre load F_s + min f, N
    "airborne_{c}.share",     // share of the window with total load ≤ 0, -
    "airborne_{c}.liftoffs",  // number of lift-offs (contact → airborne), count
    "airborne_{c}.longest_s", // longest airborne interval, s
    "stop_{c}.share",         // share of the window beyond a bump-stop clearance, -
    "stop_{c}.peak_force",    // largest elastic stop force, N
];

/// Per-instance regime columns: the largest (smallest for the load) over the corners.
pub const INSTANCE_REGIME: [&str; 8] = [
    "regime.dlc_max",            // -
    "regime.airborne_share_max", // -
    "regime.liftoffs_max",       // count
    "regime.longest_airborne_s", // s
    "regime.min_tyre_load",      // N
    "regime.stop_share_max",     // -
    "regime.stop_peak_force",    // N
    "regime.code",               // category: 0 linear, 1 airborne, 2 stops, 3 airborne+stops
];

/// The regime columns a sweep's report reads for its "Model validity" section, where the
/// table keeps them (`sweep::columns::needed`).
pub const VALIDITY_COLUMNS: [&str; 3] =
    ["regime.code", "regime.airborne_share_max", "regime.dlc_max"];

/// Names of the `regime.code` categories.
pub const REGIME_LABELS: [&str; 4] = ["linear", "airborne", "stops", "airborne+stops"];

/// The regimes of a set of instances (a scenario, a grid cell, a design's fresh roads):
/// how many ran in each `regime.code` category, and the largest airborne share and dynamic
/// load coefficient among them. Instances with a non-finite code (diverged) are left out.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RegimeTally {
    /// Instances counted.
    pub n: usize,
    /// Of those, per category of [`REGIME_LABELS`].
    pub by_code: [usize; 4],
    /// Largest `regime.airborne_share_max`, -.
    pub airborne_max: f64,
    /// Largest `regime.dlc_max`, -.
    pub dlc_max: f64,
}

impl RegimeTally {
    /// Counts one instance from its [`VALIDITY_COLUMNS`] values (code, airborne share, DLC).
    pub fn add(&mut self, [code, airborne, dlc]: [f64; 3]) {
        if !code.is_finite() {
            return;
        }
        self.n += 1;
        self.by_code[(code.max(0.0) as usize).min(3)] += 1;
        self.airborne_max = self.airborne_max.max(airborne);
        self.dlc_max = self.dlc_max.max(dlc);
    }

    /// Share of the counted instances in category `i`, - (0 when none was counted).
    pub fn share(&self, i: usize) -> f64 {
        self.by_code[i] as f64 / self.n.max(1) as f64
    }

    /// Instances that lifted a wheel (`airborne` or `airborne+stops`).
    pub fn lifted(&self) -> usize {
        self.by_code[1] + self.by_code[3]
    }
}

/// The regime columns' names, corner columns first.
pub fn regime_column_names() -> Vec<String> {
    let mut out = Vec::new();
    for c in 1..=4 {
        out.extend(
            CORNER_REGIME
                .iter()
                .map(|n| n.replace("{c}", &c.to_string())),
        );
    }
    out.extend(INSTANCE_REGIME.iter().map(|s| s.to_string()));
    out
}

/// What the regime columns of one instance are made from: the static loads and stops it
/// is judged against, and the streamed counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegimeAccumulators {
    /// Static wheel load per corner, N.
    pub static_load: [f64; 4],
    /// The suspensions' stops, if the model has them.
    pub stops: Option<[Stops; 4]>,
    /// Samples airborne (total tyre load ≤ 0).
    pub airborne: [f64; 4],
    /// Lift-offs: samples airborne whose predecessor in the window was not.
    pub liftoffs: [f64; 4],
    /// Length of the airborne run at the last sample, samples.
    pub run: [f64; 4],
    /// Longest airborne run, samples.
    pub longest: [f64; 4],
    /// Smallest dynamic tyre force (compression +), N.
    pub min_tyre: [f64; 4],
    /// Samples beyond a stop's clearance.
    pub on_stop: [f64; 4],
    /// Smallest and largest suspension travel, m.
    pub travel_min: [f64; 4],
    /// Largest suspension travel, m.
    pub travel_max: [f64; 4],
}

impl RegimeAccumulators {
    /// Empty accumulators for a car with these static loads and stops.
    pub fn new(static_load: [f64; 4], stops: Option<[Stops; 4]>) -> Self {
        RegimeAccumulators {
            static_load,
            stops,
            airborne: [0.0; 4],
            liftoffs: [0.0; 4],
            run: [0.0; 4],
            longest: [0.0; 4],
            min_tyre: [f64::INFINITY; 4],
            on_stop: [0.0; 4],
            travel_min: [f64::INFINITY; 4],
            travel_max: [f64::NEG_INFINITY; 4],
        }
    }

    /// One sample of the tyre forces (N, compression +) and travels (m) inside the window.
    #[inline]
    pub fn push(&mut self, tyre_force: &[f64; 4], travel: &[f64; 4]) {
        for c in 0..4 {
            let up = self.static_load[c] + tyre_force[c] <= 0.0;
            if up {
                if self.run[c] == 0.0 {
                    self.liftoffs[c] += 1.0;
                }
                self.airborne[c] += 1.0;
                self.run[c] += 1.0;
                self.longest[c] = self.longest[c].max(self.run[c]);
            } else {
                self.run[c] = 0.0;
            }
            self.min_tyre[c] = self.min_tyre[c].min(tyre_force[c]);
            if let Some(s) = &self.stops {
                if travel[c] < -s[c].jounce || travel[c] > s[c].rebound {
                    self.on_stop[c] += 1.0;
                }
            }
            self.travel_min[c] = self.travel_min[c].min(travel[c]);
            self.travel_max[c] = self.travel_max[c].max(travel[c]);
        }
    }
}

/// The regime columns from the accumulators after `count` samples at step `dt` (s), with
/// the corners' rms dynamic tyre force (N).
pub fn regime_columns(r: &RegimeAccumulators, count: u64, dt: f64, tyre_rms: [f64; 4]) -> Vec<f64> {
    let n = count.max(1) as f64;
    let mut out = Vec::with_capacity(4 * CORNER_REGIME.len() + INSTANCE_REGIME.len());
    let mut corner = [[0.0; 8]; 4];
    for c in 0..4 {
        let fs = r.static_load[c];
        let stop_force = r.stops.map_or(0.0, |s| {
            let st = s[c];
            st.elastic(-r.travel_min[c] - st.jounce)
                .max(st.elastic(r.travel_max[c] - st.rebound))
        });
        corner[c] = [
            fs,
            tyre_rms[c] / fs,
            if count == 0 { fs } else { fs + r.min_tyre[c] },
            r.airborne[c] / n,
            r.liftoffs[c],
            r.longest[c] * dt,
            r.on_stop[c] / n,
            stop_force,
        ];
        out.extend(corner[c]);
    }
    let max_of = |k: usize| {
        corner
            .iter()
            .map(|v| v[k])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let min_load = corner.iter().map(|v| v[2]).fold(f64::INFINITY, f64::min);
    let airborne = max_of(3) > 0.0;
    let stops = max_of(6) > 0.0;
    let code = airborne as u8 + 2 * stops as u8;
    out.extend([
        max_of(1),
        max_of(3),
        max_of(4),
        max_of(5),
        min_load,
        max_of(6),
        max_of(7),
        code as f64,
    ]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tyre-force history with known airborne intervals: corner 1 (static 1000 N) lifts
    /// for samples 3–5 and 10–13 (loads ≤ 0: the force reaches −1000 N or below), corner 2
    /// never; stops at ±0.05 m touched by corner 3's travel for 2 samples.
    #[test]
    fn regime_columns_of_a_known_history() {
        let stops = Stops {
            jounce: 0.05,
            rebound: 0.05,
            k1: 1e4,
            k3: 1e6,
            c: 0.0,
        };
        let mut r = RegimeAccumulators::new([1000.0, 2000.0, 1500.0, 1500.0], Some([stops; 4]));
        let up = |n: usize| (3..=5).contains(&n) || (10..=13).contains(&n);
        for n in 0..20 {
            let f1 = if up(n) {
                -1000.0 - n as f64
            } else {
                200.0 - 10.0 * n as f64
            };
            let t3 = match n {
                7 => -0.07,
                8 => 0.06,
                _ => 0.01,
            };
            r.push(&[f1, -1999.0, 0.0, 0.0], &[0.0, 0.0, t3, 0.0]);
        }
        let cols = regime_columns(&r, 20, 0.01, [500.0, 100.0, 0.0, 0.0]);
        let names = regime_column_names();
        let get = |n: &str| cols[names.iter().position(|m| m == n).unwrap()];
        assert_eq!(get("airborne_1.share"), 7.0 / 20.0);
        assert_eq!(get("airborne_1.liftoffs"), 2.0);
        assert!((get("airborne_1.longest_s") - 0.04).abs() < 1e-15);
        assert_eq!(get("tyre_load_1.min"), 1000.0 - 1013.0);
        assert_eq!(get("tyre_force_1.dlc"), 0.5);
        assert_eq!(get("airborne_2.share"), 0.0);
        assert_eq!(get("tyre_load_2.min"), 1.0);
        assert_eq!(get("stop_3.share"), 0.1);
        // The deeper penetration, 0.02 m in jounce: 1e4·0.02 + 1e6·0.02³.
        assert!((get("stop_3.peak_force") - (200.0 + 8.0)).abs() < 1e-9);
        assert_eq!(get("regime.code"), 3.0);
        assert_eq!(get("regime.liftoffs_max"), 2.0);
        assert_eq!(get("regime.min_tyre_load"), -13.0);
        assert_eq!(names.len(), cols.len());
    }
}
