//! What employers and seat engineers measure beyond ISO 2631-1: the EU Directive
//! 2002/44/EC daily exposure (A(8) and VDV against the action and limit values) and the
//! SEAT value of ISO 10326-1 (shared/spec/exposure.md).

use serde::Serialize;

use super::evaluator::ChannelMetrics;

/// Daily exposure action value (EAV) for A(8), m/s² (Directive 2002/44/EC, art. 3).
pub const EAV_A8: f64 = 0.5;
/// Daily exposure limit value (ELV) for A(8), m/s².
pub const ELV_A8: f64 = 1.15;
/// Exposure action value in the VDV form, m/s^1.75.
pub const EAV_VDV: f64 = 9.1;
/// Exposure limit value in the VDV form, m/s^1.75.
pub const ELV_VDV: f64 = 21.0;
/// The Directive's multiplying factor for the vertical (z) axis (1.4 for x and y).
pub const K_Z: f64 = 1.0;
/// The Directive's multiplying factor for the horizontal (x, y) axes.
pub const K_XY: f64 = 1.4;
/// The reference duration of A(8), h.
pub const REFERENCE_H: f64 = 8.0;
/// Hours are reported up to this many (a signal so weak that a value is never reached,
/// a_w = 0 included, reads as this cap instead of infinity): about 400 days of exposure.
pub const MAX_HOURS: f64 = 1.0e4;

/// Which form of the Directive reaches a value first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ExposureForm {
    /// A(8), from the weighted rms a_w.
    A8,
    /// The VDV form, from the vibration dose value.
    Vdv,
}

impl ExposureForm {
    /// 0 for A(8), 1 for VDV (the metric column's coding).
    pub fn code(self) -> f64 {
        match self {
            ExposureForm::A8 => 0.0,
            ExposureForm::Vdv => 1.0,
        }
    }

    /// Name for reports.
    pub fn label(self) -> &'static str {
        match self {
            ExposureForm::A8 => "A(8)",
            ExposureForm::Vdv => "VDV",
        }
    }
}

/// The Directive's figures of one signal for a daily exposure time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EuExposure {
    /// Daily exposure A(8) = k·a_w·√(T/8 h), m/s².
    pub a8: f64,
    /// VDV scaled to the daily exposure: k·VDV·(T/T_meas)^¼, m/s^1.75.
    pub vdv_exp: f64,
    /// Hours of exposure until the action value is reached (shorter of the two forms), h.
    pub hours_to_eav: f64,
    /// Which form reaches the action value first.
    pub eav_form: ExposureForm,
    /// Hours until the limit value is reached (shorter of the two forms), h.
    pub hours_to_elv: f64,
    /// Which form reaches the limit value first.
    pub elv_form: ExposureForm,
}

/// Hours until an A(8) value is reached: 8 h·(value/(k·a_w))², capped at [`MAX_HOURS`].
pub fn hours_to_a8(a_w: f64, k: f64, value: f64) -> f64 {
    let a = k * a_w;
    if a <= 0.0 {
        return MAX_HOURS;
    }
    (REFERENCE_H * (value / a).powi(2)).min(MAX_HOURS)
}

/// Hours until a VDV value is reached: T_meas·(value/(k·VDV))⁴, capped at [`MAX_HOURS`].
pub fn hours_to_vdv(vdv: f64, k: f64, measured_s: f64, value: f64) -> f64 {
    let v = k * vdv;
    if v <= 0.0 || measured_s <= 0.0 {
        return MAX_HOURS;
    }
    (measured_s / 3600.0 * (value / v).powi(4)).min(MAX_HOURS)
}

/// The Directive's figures for a signal of weighted rms `a_w` (m/s²) and dose `vdv`
/// (m/s^1.75) measured over `measured_s` seconds, for `daily_h` hours of exposure a day,
/// with the axis factor `k` ([`K_Z`] = 1 for z, 1.4 for x and y).
/// Where the two forms reach a value at the same time, A(8) is named.
pub fn eu_exposure(a_w: f64, vdv: f64, measured_s: f64, daily_h: f64, k: f64) -> EuExposure {
    let a8 = k * a_w * (daily_h / REFERENCE_H).sqrt();
    let vdv_exp = if measured_s > 0.0 {
        k * vdv * (daily_h * 3600.0 / measured_s).powf(0.25)
    } else {
        0.0
    };
    let pick = |a: f64, v: f64| {
        if v < a {
            (v, ExposureForm::Vdv)
        } else {
            (a, ExposureForm::A8)
        }
    };
    let (hours_to_eav, eav_form) = pick(
        hours_to_a8(a_w, k, EAV_A8),
        hours_to_vdv(vdv, k, measured_s, EAV_VDV),
    );
    let (hours_to_elv, elv_form) = pick(
        hours_to_a8(a_w, k, ELV_A8),
        hours_to_vdv(vdv, k, measured_s, ELV_VDV),
    );
    EuExposure {
        a8,
        vdv_exp,
        hours_to_eav,
        eav_form,
        hours_to_elv,
        elv_form,
    }
}

/// The Directive's figures of one evaluated vertical channel (its a_w, VDV and duration).
pub fn eu_exposure_of(m: &ChannelMetrics, daily_h: f64) -> EuExposure {
    eu_exposure(m.a_w, m.vdv, m.duration_s, daily_h, K_Z)
}

/// SEAT value, % = 100·seat/floor, for a_w or VDV of the seat surface and the floor beneath
/// it. A floor that does not move (0) gives 0 %: no transmission can be measured (the only
/// way to reach it is a perfectly flat road).
pub fn seat_value_pct(seat: f64, floor: f64) -> f64 {
    if floor > 0.0 {
        100.0 * seat / floor
    } else {
        0.0
    }
}

/// One channel of a measured record with its Directive figures (`ridesweep iso2631`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EuChannel {
    /// Channel name.
    pub name: String,
    /// Axis factor k used.
    pub k: f64,
    /// The figures.
    #[serde(flatten)]
    pub exposure: EuExposure,
}

/// The Directive's figures of measured channels (name, a_w m/s², VDV m/s^1.75, axis factor
/// k) evaluated over `measured_s` seconds, for `daily_h` hours a day.
pub fn eu_channels(
    channels: impl IntoIterator<Item = (String, f64, f64, f64)>,
    measured_s: f64,
    daily_h: f64,
) -> Vec<EuChannel> {
    channels
        .into_iter()
        .map(|(name, a_w, vdv, k)| EuChannel {
            name,
            k,
            exposure: eu_exposure(a_w, vdv, measured_s, daily_h, k),
        })
        .collect()
}

/// The table `ridesweep iso2631` prints after its own: A(8), VDV_exp and the hours to the
/// action and limit values, per channel.
pub fn eu_table(rows: &[EuChannel], daily_h: f64) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "EU Directive 2002/44/EC, daily exposure {daily_h} h (EAV {EAV_A8} m/s², {EAV_VDV} \
         m/s^1.75; ELV {ELV_A8} m/s², {ELV_VDV} m/s^1.75):"
    );
    let _ = writeln!(
        s,
        "{:<16} {:>4} {:>9} {:>9} {:>10} {:>5} {:>10} {:>5}",
        "channel", "k", "A(8)", "VDV_exp", "h to EAV", "by", "h to ELV", "by"
    );
    for r in rows {
        let e = &r.exposure;
        let _ = writeln!(
            s,
            "{:<16} {:>4} {:>9.4} {:>9.4} {:>10.3} {:>5} {:>10.3} {:>5}",
            r.name,
            r.k,
            e.a8,
            e.vdv_exp,
            e.hours_to_eav,
            e.eav_form.label(),
            e.hours_to_elv,
            e.elv_form.label()
        );
    }
    let _ = writeln!(
        s,
        "units: m/s² (A(8)), m/s^1.75 (VDV_exp), h; hours are capped at {MAX_HOURS} h; \
         \"by\": the form that reaches the value first"
    );
    s
}
