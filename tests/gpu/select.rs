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
        // On a software-only adapter (llvmpipe) auto may take the CPU path (`lanes::auto`).
        let info = list_adapters()[0].get_info();
        let name = ridesweep::gpu::context::describe_adapter(&info);
        let expected = match ridesweep::sim::lanes::auto::prefer_cpu_path(info.device_type, &name) {
            Ok(_) => "cpu",
            Err(_) => "gpu",
        };
        assert_eq!(auto.info().kind, expected);
        println!("auto: {}", auto.info().device);
        assert_eq!(
            select_backend(BackendChoice::Gpu).unwrap().info().kind,
            "gpu"
        );
    }
}

/// Issue 31 item 19: every command (`run`, `bench`, `validate`, `optimize`, `devices`) opens
/// the first adapter of [`list_adapters`], whose order is total (`context::adapter_rank`:
/// backend, type, then name, driver and ids), so two listings agree on it whatever order
/// the drivers gave.
#[test]
fn every_listing_ranks_the_adapters_alike() {
    use ridesweep::gpu::context::{adapter_rank, describe_adapter};
    let names = || -> Vec<String> {
        list_adapters()
            .iter()
            .map(|a| describe_adapter(&a.get_info()))
            .collect()
    };
    assert_eq!(names(), names());
    let ranks: Vec<_> = list_adapters()
        .iter()
        .map(|a| adapter_rank(&a.get_info()))
        .collect();
    assert!(ranks.windows(2).all(|w| w[0] <= w[1]), "{ranks:?}");
}
