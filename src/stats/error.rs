//! The one error type of the statistics library. Every variant names the value that was
//! refused, so that a sweep configuration error can be traced to its key by the caller.

/// Why a statistics or sampling call refused its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// A statistic of no data was asked for.
    #[error("{what}: empty input")]
    Empty { what: &'static str },
    /// A NaN or infinity reached a statistic; the caller must drop or report it first,
    /// because skipping it here would bias the result without anyone noticing.
    #[error("{what}: value #{index} is {value}, not finite")]
    NonFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },
    /// Two inputs that must pair up element by element do not.
    #[error("{what}: expected {expected} values, got {found}")]
    LengthMismatch {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    /// Too few samples for the statistic to be defined.
    #[error("{what}: needs at least {needed} samples, got {found}")]
    TooFew {
        what: &'static str,
        needed: usize,
        found: usize,
    },
    /// Every value of a variable is the same, so that it has no variance to divide by.
    #[error("{what}: constant input (zero variance)")]
    ZeroVariance { what: String },
    /// A confidence level (or a quantile probability) outside its open interval.
    #[error("confidence level {level} is not in (0, 1)")]
    Level { level: f64 },
    /// A probability outside [0, 1].
    #[error("probability {p} is not in [0, 1]")]
    Probability { p: f64 },
    /// Binomial counts that cannot be: no trials, or more successes than trials.
    #[error("invalid binomial counts: {successes} successes in {trials} trials")]
    Counts { successes: u64, trials: u64 },
    /// The rule of three is only defined at zero successes or zero failures.
    #[error("rule of three needs 0 or {trials} successes, got {successes}")]
    RuleOfThree { successes: u64, trials: u64 },
    /// A design with no points or no dimensions.
    #[error("design of {n} points in {d} dimensions is empty")]
    EmptyDesign { n: usize, d: usize },
    /// More dimensions than a design supports (see the design's documentation).
    #[error("{what}: {d} dimensions requested, at most {max} supported")]
    Dimensions {
        what: &'static str,
        d: usize,
        max: usize,
    },
    /// More points than a Sobol sequence of 32-bit digits holds.
    #[error("sobol: points {skip}..{skip}+{n} exceed the 2^32 points of the sequence")]
    SobolLength { n: usize, skip: u64 },
    /// A full grid with more points than memory can index.
    /// A design asked for more points than its construction can index.
    #[error("{what}: {found} points requested, at most {max} supported")]
    TooMany {
        /// Which design.
        what: &'static str,
        /// Most points.
        max: u64,
        /// Points asked for.
        found: u64,
    },
    /// Two partial aggregates that cannot be combined (a sketch of another accuracy, e.g.
    /// from another version of the program).
    #[error("{what}: cannot merge: {why}")]
    Merge { what: &'static str, why: String },
    #[error("full grid: the product of the levels overflows")]
    GridTooLarge,
    /// A grid dimension with zero levels.
    #[error("full grid: dimension {dim} has 0 levels")]
    GridLevels { dim: usize },
    /// A unit coordinate outside [0, 1] (or NaN) given to a parameter transform.
    #[error("unit coordinate {u} is not in [0, 1]")]
    Unit { u: f64 },
    /// A range bound that is NaN or infinite.
    #[error("range bound {value} is not finite")]
    BoundNotFinite { value: f64 },
    /// A range whose two ends coincide: every sample would be the same value.
    #[error("empty range: lo = hi = {lo}")]
    EmptyRange { lo: f64 },
    /// A range given upside down.
    #[error("range lo = {lo} is above hi = {hi}")]
    ReversedRange { lo: f64, hi: f64 },
    /// A log-uniform range must be positive because it is uniform in ln x.
    #[error("log-uniform range needs lo > 0, got lo = {lo}")]
    LogNonPositive { lo: f64 },
    /// A normal distribution's mean must be finite and its standard deviation positive.
    #[error("normal distribution needs a finite mean and std > 0, got mean = {mean}, std = {std}")]
    NormalParams { mean: f64, std: f64 },
    /// A pick from an empty list of choices.
    #[error("discrete choice from an empty list")]
    EmptyList,
    /// Too few bootstrap resamples for a percentile interval.
    #[error("bootstrap needs at least {needed} resamples, got {found}")]
    Resamples { needed: usize, found: usize },
    /// A least-squares problem without a unique solution (collinear inputs).
    #[error("regression: inputs are collinear (rank {rank} < {p})")]
    Collinear { rank: usize, p: usize },
}

/// Shorthand for results of this library.
pub type StatsResult<T> = std::result::Result<T, StatsError>;

/// Lets `?` carry a statistics error into the crate's error type.
impl From<StatsError> for crate::Error {
    fn from(e: StatsError) -> Self {
        crate::Error::Other(format!("statistics: {e}"))
    }
}
