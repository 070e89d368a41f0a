//! The composed shaders of a model and their compute pipelines.

use super::codegen::{generate, GeneratedWgsl};
use super::context::GpuContext;
use super::shader_source::compose;
use crate::error::Result;
use crate::iso2631::EvaluatorDesign;
use crate::model::ModelDescription;
use crate::sim::Scenario;

/// Every stage's WGSL for one model, generated pieces spliced in.
#[derive(Clone, Debug)]
pub struct ComposedShaders {
    /// `road_synth.wgsl` (entry points `road_phases`, `road_synth`).
    pub road: String,
    /// `integrate.wgsl` (entry point `integrate`).
    pub integrate: String,
    /// `iso_eval.wgsl` (entry point `iso_eval`: the ISO stage, front and band pyramid).
    pub iso: String,
    /// `probe_rng.wgsl` (entry point `probe_rng`).
    pub probe_rng: String,
    /// `probe_rhs.wgsl` (entry point `probe_rhs`).
    pub probe_rhs: String,
    /// The generated pieces and their flop counts.
    pub generated: GeneratedWgsl,
}

impl ComposedShaders {
    /// Generates and composes every stage for the model `desc` and the ISO evaluator `design`.
    pub fn new(desc: &ModelDescription, design: &EvaluatorDesign) -> Result<Self> {
        let generated = generate(desc, design);
        let pieces = [
            ("rhs", generated.rhs.as_str()),
            ("accumulate", generated.accumulate.as_str()),
            ("iso_types", generated.iso_types.as_str()),
            ("iso", generated.iso.as_str()),
            ("iso_levels", generated.iso_levels.as_str()),
            ("channels", generated.channels.as_str()),
        ];
        Ok(ComposedShaders {
            road: compose("road_synth.wgsl", &pieces)?,
            integrate: compose("integrate.wgsl", &pieces)?,
            iso: compose("iso_eval.wgsl", &pieces)?,
            probe_rng: compose("probe_rng.wgsl", &pieces)?,
            probe_rhs: compose("probe_rhs.wgsl", &pieces)?,
            generated,
        })
    }

    /// The shaders of scenario `scn` (its model, and the ISO evaluator at its rate; the
    /// coefficients do not depend on the instance, only the start index does).
    pub fn for_scenario(scn: &Scenario) -> Result<Self> {
        let base = scn.base_instance(0)?;
        Self::new(
            &scn.model,
            &crate::sim::evaluate::evaluator_design(scn, &base)?,
        )
    }

    /// (label, source, entry points) of every stage, for tests.
    pub fn stages(&self) -> Vec<(&'static str, &str, Vec<&'static str>)> {
        vec![
            (
                "road_synth.wgsl",
                &self.road,
                vec!["road_phases", "road_synth"],
            ),
            ("integrate.wgsl", &self.integrate, vec!["integrate"]),
            ("iso_eval.wgsl", &self.iso, vec!["iso_eval"]),
            ("probe_rng.wgsl", &self.probe_rng, vec!["probe_rng"]),
            ("probe_rhs.wgsl", &self.probe_rhs, vec!["probe_rhs"]),
        ]
    }
}

/// The production pipelines of one model.
pub struct Kernels {
    /// The model they were generated from (the cache key, with `dt`).
    pub desc: ModelDescription,
    /// The step they were generated for (it fixes the ISO evaluator's coefficients).
    pub dt: f64,
    /// Road phase table.
    pub road_phases: wgpu::ComputePipeline,
    /// Road grid synthesis.
    pub road_synth: wgpu::ComputePipeline,
    /// RK4 chunk.
    pub integrate: wgpu::ComputePipeline,
    /// ISO 2631 evaluation of a chunk's samples (front, then the band pyramid's levels).
    pub iso: wgpu::ComputePipeline,
    /// The generated pieces (flop counts for the bench).
    pub generated: GeneratedWgsl,
    /// Invocations per workgroup of `integrate` and `iso` (their WGSL override
    /// `WORKGROUP_SIZE`; [`crate::gpu::backend::stage_workgroup`] of the adapter).
    pub workgroup: u32,
}

impl Kernels {
    /// Generates, composes and compiles the pipelines for scenario `scn`.
    pub fn new(ctx: &GpuContext, scn: &Scenario) -> Result<Self> {
        let s = ComposedShaders::for_scenario(scn)?;
        let workgroup = crate::gpu::backend::stage_workgroup(ctx.adapter_info.device_type);
        let size = [("WORKGROUP_SIZE", workgroup as f64)];
        Ok(Kernels {
            desc: scn.model.clone(),
            dt: scn.dt,
            road_phases: ctx.pipeline("road_synth.wgsl", &s.road, "road_phases")?,
            road_synth: ctx.pipeline("road_synth.wgsl", &s.road, "road_synth")?,
            integrate: ctx.pipeline_with("integrate.wgsl", &s.integrate, "integrate", &size)?,
            iso: ctx.pipeline_with("iso_eval.wgsl", &s.iso, "iso_eval", &size)?,
            generated: s.generated,
            workgroup,
        })
    }
}
