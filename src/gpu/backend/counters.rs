//! The checks that a dispatch really ran to the end: every instance counts the steps and
//! samples it took, every channel the samples its ISO front and each band-pyramid level
//! took. A count short of the scenario's means a kernel stopped early (llvmpipe cuts loops
//! off silently at 65 535 iterations, or a dispatch was lost): an [`Error::Gpu`], never a
//! result.

use crate::error::{Error, Result};
use crate::gpu::layout::{GpuState, NO_DIVERGENCE};
use crate::iso2631::evaluator::STATE_LEN;
use crate::iso2631::octaves::{level_period, NUM_LEVELS};
use crate::iso2631::EvaluatorDesign;
use crate::sim::metrics::CHANNELS;
use crate::sim::Scenario;

/// What an instance's counters say.
pub(super) enum Counted {
    /// It diverged at this step (the counters agree with it).
    Diverged(u64),
    /// It took every step and sample.
    Complete,
}

/// Checks instance `index`'s step and sample counters in its state `st`.
pub(super) fn check_instance(scn: &Scenario, st: &GpuState, index: u64) -> Result<Counted> {
    let (steps, samples) = (st.steps_done as u64, st.samples_done as u64);
    if st.diverged_at != NO_DIVERGENCE {
        let step = st.diverged_at as u64;
        if steps != step || samples != step || step > scn.steps {
            return Err(Error::Gpu(format!(
                "instance {index}: inconsistent counters after divergence (step {step}, \
                 {steps} steps, {samples} samples)"
            )));
        }
        return Ok(Counted::Diverged(step));
    }
    if steps != scn.steps || samples != scn.steps + 1 {
        return Err(Error::Gpu(format!(
            "instance {index}: the kernel took {steps} of {} steps ({samples} of {} samples): \
             it was cut short (a driver loop limit or a lost dispatch), so no result is returned",
            scn.steps,
            scn.steps + 1
        )));
    }
    Ok(Counted::Complete)
}

/// Checks channel `ch`'s ISO record `rec` of instance `index`: its front and every level of
/// its band pyramid took all of the instance's `samples` meant for them under `design`.
pub(super) fn check_channel(
    rec: &[u32],
    samples: u64,
    design: &EvaluatorDesign,
    (index, ch): (u64, usize),
) -> Result<()> {
    let taken = rec[STATE_LEN] as u64;
    if taken != samples {
        return Err(Error::Gpu(format!(
            "instance {index}, channel {}: the ISO stage took {taken} of {samples} samples: \
             it was cut short, so no result is returned",
            CHANNELS[ch].name
        )));
    }
    for k in 0..NUM_LEVELS {
        let (taken, expected) = (
            rec[STATE_LEN + 1 + k] as u64,
            samples / level_period(design.band_decimation(), k),
        );
        if taken != expected {
            return Err(Error::Gpu(format!(
                "instance {index}, channel {}: level {k} of the band pyramid took {taken} of \
                 {expected} samples: it was cut short, so no result is returned",
                CHANNELS[ch].name
            )));
        }
    }
    Ok(())
}
