// The ISO 2631 evaluation stage, band half: the octave pyramid of the one-third-octave bank
// (IEC 61260 / ANSI S1.11 multirate structure; CPU twin `src/iso2631/octaves.rs` and step 4
// of `src/iso2631/evaluator.rs`). Entry point `iso_level_K`, dispatched after the front
// (`iso_eval.wgsl`) and after level K − 1, runs one invocation per (instance, channel): the
// chunk's level-K samples of that channel from `pyr` through octave K's three band filters
// (and Wf at its level), accumulating their squares, and through decimator K, whose every
// second output it stores as level K + 1's sample. Each level's state is a few dozen values;
// every invocation of one dispatch runs the same number of samples (no idle SIMD lanes). Its
// one loop runs at most (chunk_steps + 1)/(D_b·2^K) + 2 iterations.

#include "shared/types.wgsl"

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var<storage, read> instances: array<Instance>;
@group(0) @binding(2) var<storage, read> states: array<State>;
@group(0) @binding(3) var<storage, read_write> pyr: array<f32>;
@group(0) @binding(4) var<storage, read_write> iso_channels: array<IsoChannel>;

#generated channels
#generated iso_types
#generated iso_levels
