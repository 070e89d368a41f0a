//! How a sweep parameter's spec reads for people (reports, validation messages, the run's
//! description): the `Display` of the config layer's [`ParamSpec`], written here because
//! its numbers are the sweep's numbers for people ([`crate::sweep::number::fmt`], 4 significant
//! digits) and the config layer imports nothing from the sweep.

use std::fmt;

use crate::config::sweep_schema::ParamSpec;

impl fmt::Display for ParamSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = crate::sweep::number::fmt;
        match self {
            ParamSpec::Fixed(v) => write!(f, "{}", n(*v)),
            ParamSpec::Uniform { lo, hi, levels } => match levels {
                Some(l) => write!(f, "{l} levels from {} to {}", n(*lo), n(*hi)),
                None => write!(f, "uniform [{}, {})", n(*lo), n(*hi)),
            },
            ParamSpec::LogUniform { lo, hi, levels } => match levels {
                Some(l) => write!(f, "{l} log-spaced levels from {} to {}", n(*lo), n(*hi)),
                None => write!(f, "log-uniform [{}, {})", n(*lo), n(*hi)),
            },
            ParamSpec::Normal { mean, std } => write!(f, "normal ({}, σ = {})", n(*mean), n(*std)),
            ParamSpec::List(v) => {
                let items: Vec<String> = v.iter().map(|x| n(*x)).collect();
                write!(f, "one of {}", items.join(", "))
            }
            ParamSpec::Classes(v) => write!(f, "ISO 8608 class, one of {}", v.join(", ")),
        }
    }
}
