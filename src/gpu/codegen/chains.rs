//! The kernel's relative coordinates for the occupant chain ([`Chains`]): which degrees of
//! freedom are stored relative to a parent, and the WGSL sums that recover absolute values
//! and differences from them.

use crate::model::description::Point;
use crate::model::{ModelDescription, N_DOF};

/// Which degrees of freedom the GPU state holds relative to a parent.
///
/// The kernel keeps positions in f32, quantised to ε·|x|. For a stiff, light segment a
/// spring force k·(x_i − x_p) formed from two absolute positions carries noise ε·|x|·k/m
/// in the acceleration (thorax: 2.3e-5 m/s² at 1 cm, a few 1e-3 of its rms), which is
/// white and shows up in the high one-third-octave bands. So every degree of freedom whose
/// first link from below is a spring to another degree of freedom (the occupant chain: each
/// segment on its parent, the pelvis on the seat) is stored relative to that parent: state
/// r_i = x_i − x_p, w_i = v_i − v_p, and every link between two such degrees of freedom is
/// formed from the relative states along the chain. Accelerations stay absolute
/// (a_i = g_i / m_i, the channels' signal); dw_i/dt = a_i − a_p. The CPU reference is
/// unchanged: this is a change of the kernel's coordinates only.
#[derive(Clone, Debug)]
pub(super) struct Chains {
    /// The parent each degree of freedom is stored relative to (None: absolute).
    pub parent: [Option<usize>; N_DOF],
}

impl Chains {
    /// The parents of `desc`'s degrees of freedom: each one's first link from below, where
    /// that link's lower end is another degree of freedom.
    pub fn new(desc: &ModelDescription) -> Self {
        let mut parent = [None; N_DOF];
        for (i, slot) in parent.iter_mut().enumerate() {
            if let Some(l) = desc.links.iter().find(|l| l.upper == Point::Dof(i)) {
                if let Point::Dof(p) = l.lower {
                    *slot = Some(p);
                }
            }
        }
        // Break any cycle (none in this model): a degree of freedom whose chain returns to
        // itself stays absolute.
        for i in 0..N_DOF {
            let mut k = i;
            for _ in 0..N_DOF {
                match parent[k] {
                    Some(p) => k = p,
                    None => break,
                }
            }
            if parent[k].is_some() {
                parent[i] = None;
            }
        }
        Chains { parent }
    }

    /// [i, parent(i), …, root].
    fn chain(&self, i: usize) -> Vec<usize> {
        let mut c = vec![i];
        while let Some(p) = self.parent[*c.last().unwrap_or(&i)] {
            c.push(p);
        }
        c
    }

    /// Sum of the state entries `offset + k` over `ks`, "0.0f" when empty.
    fn sum(ks: &[usize], offset: usize) -> String {
        if ks.is_empty() {
            "0.0f".into()
        } else {
            ks.iter()
                .map(|k| format!("x[{}]", offset + k))
                .collect::<Vec<_>>()
                .join(" + ")
        }
    }

    /// Absolute position (offset 0) or velocity (offset N_DOF) of degree of freedom i.
    pub fn absolute(&self, i: usize, offset: usize) -> String {
        Self::sum(&self.chain(i), offset)
    }

    /// (x_u − x_l) (offset 0) or (v_u − v_l) (offset N_DOF) of two degrees of freedom, from
    /// the relative states below their lowest common ancestor when they share a root.
    pub fn difference(&self, u: usize, l: usize, offset: usize) -> Option<String> {
        let (cu, cl) = (self.chain(u), self.chain(l));
        let lca = cu.iter().position(|k| cl.contains(k))?;
        let lca_k = cu[lca];
        let up = &cu[..lca];
        let down = &cl[..cl.iter().position(|&k| k == lca_k).unwrap_or(cl.len())];
        Some(match (up.is_empty(), down.is_empty()) {
            (_, true) => Self::sum(up, offset),
            (true, false) => format!("-({})", Self::sum(down, offset)),
            _ => format!(
                "({}) - ({})",
                Self::sum(up, offset),
                Self::sum(down, offset)
            ),
        })
    }
}
