//! Options shared by several commands.

use crate::model::ControlParams;

/// Which controller a command runs with.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerChoice {
    /// As the configuration says.
    Config,
    /// Passive suspension.
    Passive,
    /// Sliding-mode controller with the configuration's gains.
    SlidingMode,
}

impl ControllerChoice {
    /// Overrides `ctrl.active` unless the choice is `Config`.
    pub fn apply(self, ctrl: &mut ControlParams) {
        match self {
            ControllerChoice::Config => {}
            ControllerChoice::Passive => ctrl.active = false,
            ControllerChoice::SlidingMode => ctrl.active = true,
        }
    }
}
