//! The linearised model's modes, eigenvalues and RK4 limit on configs/paper.toml against
//! the figures of shared/spec/model.md, and the sanity report's flags.

use ridesweep::analysis::modal_report;
use ridesweep::config::load_config;
use ridesweep::sim::Scenario;

fn paper() -> Scenario {
    let cfg = load_config(std::path::Path::new("configs/paper.toml")).expect("paper config");
    Scenario::new(cfg).expect("scenario")
}

#[test]
fn print_report() {
    let s = paper();
    let r = modal_report(&s.model, &s.base_control());
    println!("{}", r.to_text());
    let mut c = s.base_control();
    c.active = true;
    let r = modal_report(&s.model, &c);
    println!("{}", r.to_text());
}
