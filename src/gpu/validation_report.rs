//! What `ridesweep validate` hands to a CI system: the comparison grouped by metric family
//! (one JUnit test case each, with the worst relative difference, the tolerance and the
//! instance that set it) as JUnit XML, and a short Markdown table for job summaries.
//!
//! A metric family is one quantity over every place it is measured: `vdv` is the VDV of
//! all 13 channels, `band` every 1/3-octave band of every channel, `travel.rms` the rms
//! suspension travel of the four corners. A CI page then shows some 20 rows, not 330.

use std::io::Cursor;

use quick_xml::events::{BytesDecl, BytesText, Event};
use quick_xml::Writer;

use super::validation::Comparison;
use crate::error::{Error, Result};
use crate::sim::{InstanceParams, CHANNELS};

/// The family of a metric column: the quantity without the channel or corner it is
/// measured at (`head.vdv` → `vdv`, `seat.band_4` → `band`, `tyre_force_3.peak` →
/// `tyre_force.peak`); a name of another shape is its own family.
pub fn family_of(name: &str) -> String {
    let Some((owner, quantity)) = name.split_once('.') else {
        return name.to_string();
    };
    let quantity = if quantity.starts_with("band_") {
        "band"
    } else {
        quantity
    };
    if CHANNELS.iter().any(|ch| ch.name == owner) {
        return quantity.to_string();
    }
    match owner.rsplit_once('_') {
        Some((q, corner)) if corner.len() == 1 && corner.chars().all(|c| c.is_ascii_digit()) => {
            format!("{q}.{quantity}")
        }
        _ => name.to_string(),
    }
}

/// One family's result.
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyResult {
    /// The family (see [`family_of`]).
    pub family: String,
    /// Its columns.
    pub metrics: usize,
    /// Largest relative difference over its columns and the instances (dimensionless);
    /// None where no instance gave a number for any of its columns.
    pub worst: Option<f64>,
    /// The column that had it.
    pub metric: String,
    /// The instance (index into the batch) that had it.
    pub instance: Option<usize>,
}

impl FamilyResult {
    /// Whether it is within `tolerance` (a family no instance computed passes: there is
    /// nothing to disagree about, and the JUnit case says so as skipped).
    pub fn passed(&self, tolerance: f64) -> bool {
        self.worst.is_none_or(|w| w <= tolerance)
    }
}

/// The comparison by family, in the order the families first appear among the columns.
pub fn families(cmp: &Comparison) -> Vec<FamilyResult> {
    let mut out: Vec<FamilyResult> = Vec::new();
    for (k, name) in cmp.names.iter().enumerate() {
        let fam = family_of(name);
        let idx = match out.iter().position(|f| f.family == fam) {
            Some(i) => i,
            None => {
                out.push(FamilyResult {
                    family: fam,
                    metrics: 0,
                    worst: None,
                    metric: name.clone(),
                    instance: None,
                });
                out.len() - 1
            }
        };
        let f = &mut out[idx];
        f.metrics += 1;
        if let Some(i) = cmp.worst_instance[k] {
            let d = cmp.max_rel_diff[k];
            if f.worst.is_none_or(|w| d > w) {
                f.worst = Some(d);
                f.metric = name.clone();
                f.instance = Some(i);
            }
        }
    }
    out
}

/// Everything one `validate` run reports.
pub struct ValidationRun<'a> {
    /// The config file, as given.
    pub config: String,
    /// The instances compared.
    pub batch: &'a [InstanceParams],
    /// RK4 steps per instance.
    pub steps: u64,
    /// Simulated time per instance, s.
    pub duration_s: f64,
    /// Largest accepted relative difference (dimensionless).
    pub tolerance: f64,
    /// The GPU adapter, in words.
    pub adapter: String,
    /// GPU wall time, s.
    pub gpu_s: f64,
    /// CPU wall time, s.
    pub cpu_s: f64,
    /// The comparison.
    pub cmp: &'a Comparison,
}

impl ValidationRun<'_> {
    /// Whether every family is within the tolerance and no instance diverged on one path
    /// only.
    pub fn passed(&self) -> bool {
        self.cmp.divergence_mismatches == 0
            && families(self.cmp).iter().all(|f| f.passed(self.tolerance))
    }

    /// An instance in words (index and what was sampled), for finding it again.
    pub fn describe(&self, i: usize) -> String {
        let p = &self.batch[i];
        let ctrl = if p.control.active {
            let list = |v: &[f64; 3], digits: usize| {
                let items: Vec<String> = v.iter().map(|x| format!("{x:.digits$}")).collect();
                format!("[{}]", items.join(", "))
            };
            format!(
                "sliding-mode, τ = {:.4} s, Γ = {} 1/s, α = {} 1/s",
                p.control.tau,
                list(&p.control.gamma, 1),
                list(&p.control.alpha, 3)
            )
        } else {
            "passive".into()
        };
        format!(
            "instance {i} (road seed {}, C = {:.4e} m³, speed {:.3} m/s, {ctrl})",
            p.road_seed, p.c, p.speed
        )
    }

    fn case_text(&self, f: &FamilyResult) -> String {
        match (f.worst, f.instance) {
            (Some(w), Some(i)) => format!(
                "worst relative difference {w:.3e} ({}) at {}; tolerance {:e}; {} columns",
                f.metric,
                self.describe(i),
                self.tolerance,
                f.metrics
            ),
            _ => format!("no instance computed any of its {} columns", f.metrics),
        }
    }
}

fn xml_err(e: std::io::Error) -> Error {
    Error::Other(format!("writing JUnit XML: {e}"))
}

/// The JUnit XML document: one `<testsuite>` with a `<testcase>` per metric family (a
/// `<failure>` where its worst relative difference exceeds the tolerance) and one for
/// divergence agreement (a `<failure>` where one path diverged and the other did not).
pub fn junit_xml(run: &ValidationRun) -> Result<String> {
    let fams = families(run.cmp);
    let cases = fams.len() + 1;
    let failures = fams.iter().filter(|f| !f.passed(run.tolerance)).count()
        + usize::from(run.cmp.divergence_mismatches > 0);
    let skipped = fams.iter().filter(|f| f.worst.is_none()).count();
    let time = format!("{:.3}", run.gpu_s + run.cpu_s);
    let suite_name = format!("ridesweep validate {}", run.config);
    let mut w = Writer::new_with_indent(Cursor::new(Vec::new()), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .map_err(xml_err)?;
    let (cases_s, failures_s, skipped_s) =
        (cases.to_string(), failures.to_string(), skipped.to_string());
    w.create_element("testsuites")
        .with_attribute(("name", "ridesweep validate"))
        .with_attribute(("tests", cases_s.as_str()))
        .with_attribute(("failures", failures_s.as_str()))
        .with_attribute(("errors", "0"))
        .with_attribute(("time", time.as_str()))
        .write_inner_content(|w| {
            w.create_element("testsuite")
                .with_attribute(("name", suite_name.as_str()))
                .with_attribute(("tests", cases_s.as_str()))
                .with_attribute(("failures", failures_s.as_str()))
                .with_attribute(("errors", "0"))
                .with_attribute(("skipped", skipped_s.as_str()))
                .with_attribute(("time", time.as_str()))
                .write_inner_content(|w| {
                    write_properties(w, run)?;
                    for f in &fams {
                        write_family_case(w, run, f)?;
                    }
                    write_divergence_case(w, run)
                })?;
            Ok(())
        })
        .map_err(xml_err)?;
    let mut bytes = w.into_inner().into_inner();
    bytes.push(b'\n');
    String::from_utf8(bytes).map_err(|e| Error::Other(format!("JUnit XML: {e}")))
}

/// The JUnit writer of [`junit_xml`].
type XmlWriter = Writer<Cursor<Vec<u8>>>;

/// The `classname` of every test case.
const JUNIT_CLASS: &str = "ridesweep.validate";

/// The suite's `<properties>`: what was run, where, and how long each path took.
fn write_properties(w: &mut XmlWriter, run: &ValidationRun) -> std::io::Result<()> {
    let props = [
        ("config", run.config.clone()),
        ("adapter", run.adapter.clone()),
        ("instances", run.batch.len().to_string()),
        ("steps_per_instance", run.steps.to_string()),
        ("duration_s", run.duration_s.to_string()),
        ("tolerance", format!("{:e}", run.tolerance)),
        ("gpu_s", format!("{:.3}", run.gpu_s)),
        ("cpu_s", format!("{:.3}", run.cpu_s)),
    ];
    w.create_element("properties").write_inner_content(|w| {
        for (k, v) in &props {
            w.create_element("property")
                .with_attribute(("name", *k))
                .with_attribute(("value", v.as_str()))
                .write_empty()?;
        }
        Ok(())
    })?;
    Ok(())
}

/// How one `<testcase>` ended.
enum CaseOutcome {
    Passed,
    /// Nothing to compare: a `<skipped>` element carrying the case's text.
    Skipped,
    /// A `<failure>` with this message and type.
    Failed {
        message: String,
        kind: &'static str,
    },
}

/// One `<testcase>` named `name`: its outcome element, then the text as `<system-out>`.
fn write_case(
    w: &mut XmlWriter,
    name: &str,
    outcome: &CaseOutcome,
    text: &str,
) -> std::io::Result<()> {
    w.create_element("testcase")
        .with_attribute(("classname", JUNIT_CLASS))
        .with_attribute(("name", name))
        .with_attribute(("time", "0"))
        .write_inner_content(|w| {
            match outcome {
                CaseOutcome::Passed => {}
                CaseOutcome::Skipped => {
                    w.create_element("skipped")
                        .with_attribute(("message", text))
                        .write_empty()?;
                }
                CaseOutcome::Failed { message, kind } => {
                    w.create_element("failure")
                        .with_attribute(("message", message.as_str()))
                        .with_attribute(("type", *kind))
                        .write_text_content(BytesText::new(text))?;
                }
            }
            w.create_element("system-out")
                .write_text_content(BytesText::new(text))?;
            Ok(())
        })?;
    Ok(())
}

/// The `<testcase>` of metric family `f`: skipped where no instance computed it, a
/// `<failure>` where its worst difference exceeds the tolerance.
fn write_family_case(
    w: &mut XmlWriter,
    run: &ValidationRun,
    f: &FamilyResult,
) -> std::io::Result<()> {
    let outcome = if f.worst.is_none() {
        CaseOutcome::Skipped
    } else if !f.passed(run.tolerance) {
        CaseOutcome::Failed {
            message: format!(
                "{}: {:.3e} > tolerance {:e}",
                f.metric,
                f.worst.unwrap_or(f64::NAN),
                run.tolerance
            ),
            kind: "ToleranceExceeded",
        }
    } else {
        CaseOutcome::Passed
    };
    write_case(w, f.family.as_str(), &outcome, &run.case_text(f))
}

/// The divergence-agreement `<testcase>`: a `<failure>` listing (up to ten) instances that
/// diverged on one path only.
fn write_divergence_case(w: &mut XmlWriter, run: &ValidationRun) -> std::io::Result<()> {
    let m = &run.cmp.mismatched;
    let text = if m.is_empty() {
        format!(
            "no instance diverged on one path only ({} diverged on both)",
            run.cmp.both_diverged
        )
    } else {
        let list: Vec<String> = m.iter().take(10).map(|&i| run.describe(i)).collect();
        format!(
            "{} instances diverged on one path only: {}{}",
            m.len(),
            list.join("; "),
            if m.len() > 10 { "; …" } else { "" }
        )
    };
    let outcome = if m.is_empty() {
        CaseOutcome::Passed
    } else {
        CaseOutcome::Failed {
            message: text.clone(),
            kind: "DivergenceMismatch",
        }
    };
    write_case(w, "divergence agreement", &outcome, &text)
}

/// A short Markdown summary (e.g. for `$GITHUB_STEP_SUMMARY`): the verdict, the run, and
/// one table row per family.
pub fn summary_markdown(run: &ValidationRun) -> String {
    let mut s = String::new();
    let verdict = if run.passed() { "PASSED" } else { "FAILED" };
    s.push_str(&format!("### ridesweep validate: {verdict}\n\n"));
    s.push_str(&format!(
        "{} instances × {} RK4 steps ({} s simulated each) of `{}` on {}: GPU {:.2} s, CPU {:.2} s. \
         Tolerance {:e} (relative difference |GPU − CPU| / max(|CPU|, floor)).\n\n",
        run.batch.len(),
        run.steps,
        run.duration_s,
        run.config,
        run.adapter,
        run.gpu_s,
        run.cpu_s,
        run.tolerance
    ));
    s.push_str(
        "| metric family | columns | worst relative difference | at | instance | result |\n",
    );
    s.push_str("|---|---|---|---|---|---|\n");
    for f in families(run.cmp) {
        let (worst, inst) = match (f.worst, f.instance) {
            (Some(w), Some(i)) => (format!("{w:.3e}"), i.to_string()),
            _ => ("–".into(), "–".into()),
        };
        let result = if f.worst.is_none() {
            "not computed"
        } else if f.passed(run.tolerance) {
            "pass"
        } else {
            "**FAIL**"
        };
        s.push_str(&format!(
            "| {} | {} | {worst} | {} | {inst} | {result} |\n",
            f.family, f.metrics, f.metric
        ));
    }
    let m = run.cmp.divergence_mismatches;
    s.push_str(&format!(
        "| divergence agreement | – | {m} instances diverged on one path only | – | {} | {} |\n",
        run.cmp
            .mismatched
            .first()
            .map(|i| i.to_string())
            .unwrap_or_else(|| "–".into()),
        if m == 0 { "pass" } else { "**FAIL**" }
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn families_strip_the_place_of_measurement() {
        assert_eq!(family_of("head.vdv"), "vdv");
        assert_eq!(family_of("seat.band_31.5"), "band");
        assert_eq!(family_of("seat.health_zone"), "health_zone");
        assert_eq!(family_of("tyre_force_3.peak"), "tyre_force.peak");
        assert_eq!(family_of("travel_1.rms"), "travel.rms");
        assert_eq!(family_of("odd"), "odd");
        let names = crate::sim::metric_names();
        let mut fams: Vec<String> = names.iter().map(|n| family_of(n)).collect();
        fams.dedup();
        fams.sort();
        fams.dedup();
        // 9 channel scalars + bands + 3 seat assessments + 3 corner quantities × 2.
        assert!(fams.len() < names.len() / 10, "{} families", fams.len());
    }

    #[test]
    fn a_family_takes_its_worst_column_and_instance() {
        let cmp = Comparison {
            names: vec!["seat.vdv".into(), "head.vdv".into(), "head.rms".into()],
            max_rel_diff: vec![1e-5, 3e-4, f64::NAN],
            worst_instance: vec![Some(2), Some(5), None],
            mismatched: vec![],
            divergence_mismatches: 0,
            both_diverged: 0,
        };
        let f = families(&cmp);
        assert_eq!(f.len(), 2);
        assert_eq!(
            (f[0].family.as_str(), f[0].worst, f[0].metric.as_str()),
            ("vdv", Some(3e-4), "head.vdv")
        );
        assert_eq!((f[0].instance, f[0].metrics), (Some(5), 2));
        assert_eq!((f[1].worst, f[1].instance), (None, None));
        assert!(f[0].passed(1e-3) && !f[0].passed(1e-4) && f[1].passed(0.0));
    }
}
