//! Issue 31 item 8: the default memory budget follows the limits of the process, read
//! from a tree laid out as `/proc` and `/sys/fs/cgroup` are (`budget::Limits::under`):
//! cgroup v2 `memory.max` (the smallest on the path up to the root), cgroup v1
//! `memory.limit_in_bytes`, RLIMIT_AS and RLIMIT_DATA from `/proc/self/limits`.

use std::path::Path;

use ridesweep::sweep::budget::Limits;

const LIMITS: &str =
    "Limit                     Soft Limit           Hard Limit           Units     \n\
Max cpu time              unlimited            unlimited            seconds   \n\
Max data size             DATA                 unlimited            bytes     \n\
Max stack size            8388608              unlimited            bytes     \n\
Max address space         AS                   unlimited            bytes     \n";

fn tree(root: &Path, files: &[(&str, &str)]) {
    for (p, text) in files {
        let p = root.join(p);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
}

fn limits(data: &str, r#as: &str) -> String {
    LIMITS.replace("DATA", data).replace("AS     ", r#as)
}

#[test]
fn the_default_budget_is_a_quarter_of_the_smallest_limit_of_the_process() {
    let gib = 1u64 << 30;
    let t = tempfile::tempdir().unwrap();
    // 16 GiB machine, a Slurm job of 4 GiB (cgroup v2) whose step is limited to 3 GiB.
    let v2 = t.path().join("v2");
    tree(
        &v2,
        &[
            (
                "proc/meminfo",
                "MemTotal:       16777216 kB\nMemFree: 1 kB\n",
            ),
            ("proc/self/limits", &limits("unlimited", "unlimited")),
            ("proc/self/cgroup", "0::/slurm/uid_1/job_7/step_0\n"),
            ("sys/fs/cgroup/memory.max", "max\n"),
            ("sys/fs/cgroup/slurm/uid_1/job_7/memory.max", "4294967296\n"),
            (
                "sys/fs/cgroup/slurm/uid_1/job_7/step_0/memory.max",
                "3221225472\n",
            ),
        ],
    );
    let l = Limits::under(&v2);
    assert_eq!(l.mem_total, Some(16 * gib));
    assert_eq!((l.address_space, l.data), (None, None));
    assert_eq!(
        l.cgroup,
        Some((
            3 * gib,
            "/sys/fs/cgroup/slurm/uid_1/job_7/step_0/memory.max".to_string()
        ))
    );
    let (b, say) = l.default_budget();
    assert_eq!(b, 3 * gib / 4);
    assert_eq!(
        say.unwrap(),
        "memory budget 768.0 MiB: a quarter of the cgroup memory limit \
         (/sys/fs/cgroup/slurm/uid_1/job_7/step_0/memory.max) of 3.0 GiB; pass --memory to set it"
    );
    // cgroup v1 with an unlimited root (2⁶³ rounded to a page), ulimit -d of 2 GiB and
    // ulimit -v of 6 GiB: the data limit is the smallest.
    let v1 = t.path().join("v1");
    tree(
        &v1,
        &[
            ("proc/meminfo", "MemTotal:       16777216 kB\n"),
            ("proc/self/limits", &limits("2147483648", "6442450944")),
            (
                "proc/self/cgroup",
                "5:cpu,cpuacct:/x\n4:memory:/docker/abc\n",
            ),
            (
                "sys/fs/cgroup/memory/memory.limit_in_bytes",
                "9223372036854771712\n",
            ),
            (
                "sys/fs/cgroup/memory/docker/abc/memory.limit_in_bytes",
                "8589934592\n",
            ),
        ],
    );
    let l = Limits::under(&v1);
    assert_eq!((l.data, l.address_space), (Some(2 * gib), Some(6 * gib)));
    assert_eq!(l.cgroup.as_ref().map(|c| c.0), Some(8 * gib));
    let (b, say) = l.default_budget();
    assert_eq!(b, gib / 2);
    assert!(say
        .unwrap()
        .contains("data-segment limit (ulimit -d) of 2.0 GiB"));
    // No limit below the machine's memory: a quarter of it, and nothing to say.
    let free = t.path().join("free");
    tree(
        &free,
        &[
            ("proc/meminfo", "MemTotal:       16777216 kB\n"),
            ("proc/self/limits", &limits("unlimited", "unlimited")),
            ("proc/self/cgroup", "0::/\n"),
            ("sys/fs/cgroup/memory.max", "max\n"),
        ],
    );
    assert_eq!(Limits::under(&free).default_budget(), (4 * gib, None));
    // Nothing readable: the fallback.
    let none = Limits::under(&t.path().join("nothing"));
    assert_eq!(none, Limits::default());
    assert_eq!(
        none.default_budget(),
        (ridesweep::sweep::budget::FALLBACK_BYTES, None)
    );
}
