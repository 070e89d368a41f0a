//! `run` and `optimize` from Python: the CLI's own entry points (`sweep::run_sweep` and
//! the report, `cli::optimize_cmd::run_with_backend`) on a worker thread with the GIL
//! released, through a backend wrapper that counts finished instances for a progress bar
//! and refuses the next sub-batch once Ctrl-C (KeyboardInterrupt) was pressed. What was
//! finished stays in the folder as the CLI leaves it after a kill, so `resume=True`
//! continues it.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

use pyo3::prelude::*;
use ridesweep::error::{Error, Result};
use ridesweep::gpu::BackendChoice;
use ridesweep::sim::{Backend, BackendInfo, InstanceOutcome, InstanceParams, Scenario};

use crate::config::{config_file, load_sweep};
use crate::{arg_error, guarded, to_py, OrPy};

/// What the Python side shares with the worker: stop asked, instances finished.
#[derive(Default)]
struct Watch {
    cancel: AtomicBool,
    done: AtomicU64,
}

/// A backend that counts finished instances into `watch.done` and refuses every batch
/// once `watch.cancel` is set (the runner then stops with that error; finished part files
/// stay, as after a kill).
struct Watched<'a> {
    inner: &'a dyn Backend,
    watch: &'a Watch,
}

impl Watched<'_> {
    fn guarded(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
        run: impl FnOnce(&(dyn Fn(u64) + Sync)) -> Result<Vec<InstanceOutcome>>,
    ) -> Result<Vec<InstanceOutcome>> {
        if self.watch.cancel.load(Ordering::SeqCst) {
            return Err(Error::Other(
                "interrupted (KeyboardInterrupt): the finished batches are kept; run again \
                 with resume=True to continue"
                    .into(),
            ));
        }
        let base = self.watch.done.load(Ordering::SeqCst);
        let steps = scn.steps.max(1);
        let len = batch.len() as u64;
        let count = |d: u64| {
            progress(d);
            self.watch
                .done
                .fetch_max(base + (d / steps).min(len), Ordering::SeqCst);
        };
        let out = run(&count)?;
        self.watch.done.store(base + len, Ordering::SeqCst);
        Ok(out)
    }
}

impl Backend for Watched<'_> {
    fn info(&self) -> BackendInfo {
        self.inner.info()
    }
    fn max_batch(&self, scn: &Scenario) -> usize {
        self.inner.max_batch(scn)
    }
    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<InstanceOutcome>> {
        self.guarded(scn, batch, progress, |p| {
            self.inner.run_batch(scn, batch, p)
        })
    }
    fn run_batch_kept(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
        kept: &[bool],
    ) -> Result<Vec<InstanceOutcome>> {
        self.guarded(scn, batch, progress, |p| {
            self.inner.run_batch_kept(scn, batch, p, kept)
        })
    }
}

/// `--backend NAME`.
fn backend_choice(py: Python<'_>, name: &str) -> PyResult<BackendChoice> {
    Ok(match name {
        "auto" => BackendChoice::Auto,
        "gpu" => BackendChoice::Gpu,
        "cpu" => BackendChoice::Cpu,
        "synthetic" => BackendChoice::Synthetic,
        other => {
            return Err(arg_error(
                py,
                "backend",
                format!("unknown backend `{other}` (auto, gpu, cpu or synthetic)"),
            ))
        }
    })
}

/// Runs `work` with the backend `choice` names (made on the worker thread, wrapped in
/// [`Watched`]) while this thread, the GIL released between looks, hands progress to
/// `progress(done, total)` and checks for Ctrl-C: a KeyboardInterrupt (or an exception raised
/// by `progress`) stops the worker at its next sub-batch and is raised once it stopped.
fn watched<T: Send>(
    py: Python<'_>,
    choice: BackendChoice,
    progress: Option<&Bound<'_, PyAny>>,
    total: Option<u64>,
    work: impl FnOnce(&dyn Backend) -> anyhow::Result<T> + Send,
) -> PyResult<T> {
    let watch = Watch::default();
    std::thread::scope(|s| {
        let w = &watch;
        let handle = s.spawn(move || {
            let inner = ridesweep::gpu::select_backend(choice)?;
            work(&Watched {
                inner: inner.as_ref(),
                watch: w,
            })
        });
        let mut raised: Option<PyErr> = None;
        let mut shown = u64::MAX;
        while !handle.is_finished() {
            py.detach(|| std::thread::sleep(Duration::from_millis(25)));
            if raised.is_some() {
                continue;
            }
            let done = watch.done.load(Ordering::SeqCst);
            let looked = py.check_signals().and_then(|()| match progress {
                Some(cb) if done != shown => cb.call1((done, total)).map(|_| ()),
                _ => Ok(()),
            });
            shown = done;
            if let Err(e) = looked {
                watch.cancel.store(true, Ordering::SeqCst);
                raised = Some(e);
            }
        }
        let result = handle.join();
        if let Some(e) = raised {
            return Err(e);
        }
        match result {
            Ok(r) => r.map_err(|e| to_py(py, &e)),
            Err(payload) => std::panic::resume_unwind(payload),
        }
    })
}

/// `ridesweep run CONFIG --out OUT --backend B [--resume] [--memory M] [--shard K/N]`.
/// `progress(done, total)` is called with the instances computed so far and the shard's. Returns JSON:
/// instances, diverged, computed_batches, resumed_batches, total, out, report.
#[pyfunction]
#[pyo3(signature = (text, path, out, backend="auto", resume=false, memory=None, shard="1/1", progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    text: &str,
    path: PathBuf,
    out: PathBuf,
    backend: &str,
    resume: bool,
    memory: Option<u64>,
    shard: &str,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<String> {
    guarded(py, || {
        let (cfg, sw) = load_sweep(text, &path).or_py(py)?;
        let choice = backend_choice(py, backend)?;
        let shard: ridesweep::sweep::Shard = shard
            .parse()
            .map_err(|e| arg_error(py, "shard", format!("`{shard}`: {e}")))?;
        let total = shard.count(ridesweep::sweep::Plan::new(&cfg, &sw).or_py(py)?.len());
        let opts = ridesweep::sweep::RunOptions {
            out: out.clone(),
            shard,
            resume,
            progress: false,
            memory,
        };
        let (report, md) = watched(py, choice, progress.as_ref(), Some(total), |b| {
            // As `ridesweep run`: a sampled point outside its domain is said against the
            // config's line; the report is derived from the written results.
            let r = ridesweep::sweep::run_sweep(&cfg, &sw, b, &opts)
                .map_err(|e| ridesweep::config::load::in_config(&path, e))?;
            let md = ridesweep::report::write_report_with(&opts.out, memory)?;
            Ok((r, md))
        })?;
        Ok(serde_json::json!({
            "instances": report.instances,
            "diverged": report.diverged,
            "computed_batches": report.computed_batches,
            "resumed_batches": report.resumed_batches,
            "total": total,
            "out": out,
            "report": md,
        })
        .to_string())
    })
}

/// `ridesweep optimize CONFIG --out OUT --backend B [--resume] [--front SPEC]…`, the
/// CLI's own function. A config given as text is written to a temporary file first (the
/// optimiser reads a path; errors found later name that file).
#[pyfunction]
#[pyo3(signature = (text, path, out, backend="auto", resume=false, fronts=Vec::new(), progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn optimize(
    py: Python<'_>,
    text: &str,
    path: PathBuf,
    out: PathBuf,
    backend: &str,
    resume: bool,
    fronts: Vec<String>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<()> {
    guarded(py, || {
        let choice = backend_choice(py, backend)?;
        let front = fronts
            .iter()
            .map(|f| {
                f.parse::<ridesweep::optimize::FrontSpec>()
                    .map_err(|e| arg_error(py, "fronts", format!("`{f}`: {e}")))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let dir = tempfile::tempdir().or_py(py)?;
        let config = config_file(text, &path, dir.path()).or_py(py)?;
        ridesweep::optimize::validate::load(&config).or_py(py)?;
        let args = ridesweep::cli::optimize_cmd::OptimizeArgs {
            config,
            out: Some(out),
            backend: choice,
            resume,
            front,
            quiet: true,
        };
        watched(py, choice, progress.as_ref(), None, |b| {
            ridesweep::cli::optimize_cmd::run_with_backend(&args, b)
        })
    })
}
