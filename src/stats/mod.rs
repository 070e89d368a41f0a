//! Statistics and sampling: proportion intervals (Wilson, Clopper–Pearson, rule of three),
//! summaries, designs of experiments in the unit hypercube (random, LHS, Sobol', grid,
//! Saltelli) with parameter transforms, Sobol' sensitivity indices, rank correlation and
//! standardised regression coefficients; statistics that parts and shards compute apart and
//! merge (`mergeable`: moments, event counts; `sketch`: quantiles in bounded memory,
//! DDSketch with a stated relative error).
//!
//! Every random draw comes from [`crate::road::rng`] (streams `Sampling` and
//! `Bootstrap`), so all results are reproducible from their seeds.

pub mod correlation;
pub mod error;
pub mod intervals;
mod joe_kuo;
pub mod mergeable;
pub mod saltelli;
pub mod sampling;
pub mod sketch;
pub mod sobol_indices;
pub mod sobol_seq;
pub mod summary;
pub mod transform;

pub use correlation::{pearson, ranks, spearman, spearman_inputs, src, Src};
pub use error::{StatsError, StatsResult};
pub use intervals::{
    clopper_pearson, proportion, rule_of_three, wilson, IntervalMethod, Proportion, DEFAULT_LEVEL,
};
pub use mergeable::{EventCount, Moments};
pub use saltelli::{
    saltelli, SaltelliDesign, SaltelliLayout, SaltelliOutputs, SaltelliSampler, MAX_SALTELLI_DIM,
};
pub use sampling::{
    full_grid, full_grid_ends, grid_cells, grid_point_ends, latin_hypercube, random, random_point,
    Design, KeyedPermutation, LatinHypercube, MAX_RANDOM_DIM,
};
pub use sketch::QuantileSketch;
pub use sobol_indices::{sobol_indices, SobolIndices, SobolOptions, DEFAULT_RESAMPLES};
pub use sobol_seq::{sobol, sobol_scrambled, SobolSequence, MAX_SOBOL_DIM};
pub use summary::{mean, quantile, quantile_sorted, std_dev, summarize, variance, Summary};
pub use transform::{log_uniform, normal, pick, pick_index, uniform, Transform};
