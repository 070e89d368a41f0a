//! Backend selection: `auto` takes the adapter where there is one, `cpu` the CPU.

use ridesweep::gpu::{list_adapters, select_backend, BackendChoice};

#[test]
fn select_backend_follows_the_choice() {
    let cpu = select_backend(BackendChoice::Cpu).unwrap();
    assert_eq!(cpu.info().kind, "cpu");
    let auto = select_backend(BackendChoice::Auto).unwrap();
    if list_adapters().is_empty() {
        println!("SKIPPED: no GPU adapter (auto fell back to the CPU)");
        assert_eq!(auto.info().kind, "cpu");
        assert!(matches!(
            select_backend(BackendChoice::Gpu),
            Err(ridesweep::Error::Gpu(_))
        ));
    } else {
        assert_eq!(auto.info().kind, "gpu");
        println!("auto: {}", auto.info().device);
        assert_eq!(
            select_backend(BackendChoice::Gpu).unwrap().info().kind,
            "gpu"
        );
    }
}
