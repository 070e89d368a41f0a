//! Ask/tell over the `cmaes` crate by deterministic replay.
//!
//! `cmaes` 0.2 evaluates its objective itself, one point at a time, inside
//! `CMAES::next()`; it has no ask/tell. But it first samples a generation's whole
//! population and only then evaluates it, and it is deterministic from its seed. So the
//! population of generation g is obtained by building a fresh `CMAES` from the seed,
//! replaying generations 0 … g − 1 with the fitness values already recorded (each point
//! checked against the recorded one, bit for bit), and recording, not evaluating, the
//! points it asks in generation g. The caller evaluates them as ONE backend batch and
//! tells the values by appending them to the record. Replay costs O(g²) CMA-ES updates
//! (microseconds for a few variables), and a resumed run replays `history.csv` the same
//! way: the record is the optimiser's whole state.

use std::cell::RefCell;

use cmaes::{CMAESOptions, DVector};

use crate::error::{Error, Result};

/// One told evaluation: the optimiser's point and its fitness (lower is better).
#[derive(Clone, Debug, PartialEq)]
pub struct Told {
    /// The point as the optimiser asked it (unit-cube coordinates before mirroring).
    pub x: Vec<f64>,
    /// Its fitness.
    pub fitness: f64,
}

/// What the optimiser asks next.
#[derive(Clone, Debug, PartialEq)]
pub enum Asked {
    /// The next generation's population.
    Population(Vec<Vec<f64>>),
    /// It stopped after the recorded generations (a termination criterion of the crate).
    Terminated(String),
}

/// The CMA-ES settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Initial mean (unit cube).
    pub mean: Vec<f64>,
    /// Initial step size.
    pub sigma: f64,
    /// Population λ.
    pub population: usize,
    /// Sampler seed.
    pub seed: u64,
}

/// The population of generation `told.len()`, replaying the generations told so far.
pub fn ask(s: &Settings, told: &[Vec<Told>]) -> Result<Asked> {
    struct Replay {
        generation: usize,
        candidate: usize,
        asked: Vec<Vec<f64>>,
        mismatch: Option<String>,
    }
    let g = told.len();
    let state = RefCell::new(Replay {
        generation: 0,
        candidate: 0,
        asked: Vec::new(),
        mismatch: None,
    });
    let f = |x: &DVector<f64>| -> f64 {
        let mut st = state.borrow_mut();
        let (gen, cand) = (st.generation, st.candidate);
        st.candidate += 1;
        if gen < g {
            match told[gen].get(cand) {
                Some(t) if t.x.as_slice() == x.as_slice() => t.fitness,
                Some(t) => {
                    st.mismatch.get_or_insert(format!(
                        "generation {gen} candidate {cand}: the optimiser asks {:?}, the record \
                         holds {:?}",
                        x.as_slice(),
                        t.x
                    ));
                    t.fitness
                }
                None => {
                    st.mismatch.get_or_insert(format!(
                        "generation {gen}: the record holds {} candidates, the optimiser asks more",
                        told[gen].len()
                    ));
                    0.0
                }
            }
        } else {
            st.asked.push(x.iter().copied().collect());
            0.0
        }
    };
    let mut cm = CMAESOptions::new(s.mean.clone(), s.sigma)
        .population_size(s.population)
        .seed(s.seed)
        .build(f)
        .map_err(|e| Error::Other(format!("CMA-ES options refused: {e:?}")))?;
    for gen in 0..=g {
        {
            let mut st = state.borrow_mut();
            st.generation = gen;
            st.candidate = 0;
        }
        let end = cm.next();
        if let Some(m) = state.borrow().mismatch.clone() {
            return Err(Error::Other(format!(
                "the recorded history does not replay ({m}): it was written by another \
                 configuration or version; start again in a new --out"
            )));
        }
        if gen < g && told[gen].len() != s.population {
            return Err(Error::Other(format!(
                "generation {gen} of the record holds {} candidates, the population is {}",
                told[gen].len(),
                s.population
            )));
        }
        if gen < g {
            if let Some(t) = end {
                return Ok(Asked::Terminated(format!("{:?}", t.reasons)));
            }
        }
    }
    drop(cm);
    Ok(Asked::Population(state.into_inner().asked))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere(x: &[f64]) -> f64 {
        x.iter().map(|v| (v - 0.3) * (v - 0.3)).sum()
    }

    #[test]
    fn replay_equals_a_direct_run_and_converges() {
        let s = Settings {
            mean: vec![0.8, 0.8],
            sigma: 0.3,
            population: 6,
            seed: 7,
        };
        let mut told: Vec<Vec<Told>> = Vec::new();
        for _ in 0..40 {
            let Asked::Population(p) = ask(&s, &told).unwrap() else {
                break;
            };
            told.push(
                p.into_iter()
                    .map(|x| Told {
                        fitness: sphere(&x),
                        x,
                    })
                    .collect(),
            );
        }
        // The same run by the crate itself.
        let mut direct = CMAESOptions::new(s.mean.clone(), s.sigma)
            .population_size(6)
            .seed(7)
            .build(|x: &DVector<f64>| sphere(x.as_slice()))
            .unwrap();
        for _ in 0..told.len() {
            let _ = direct.next();
        }
        let best = told
            .iter()
            .flatten()
            .map(|t| t.fitness)
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-6, "{best}");
        assert!(
            (direct.overall_best_individual().unwrap().value - best).abs() < 1e-15,
            "replay differs from the crate's own run"
        );
        // A tampered record is refused.
        told[0][0].x[0] += 1e-9;
        assert!(ask(&s, &told[..2]).is_err());
    }
}
