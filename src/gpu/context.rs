//! Getting a device, kept apart from doing work on it: [`GpuContext::new`] picks an adapter
//! (Vulkan first; llvmpipe counts), [`GpuContext::from_parts`] takes a device a caller (a
//! test) made itself. The context also owns the error plumbing: error scopes around work,
//! the device-lost callback, and the one readback helper, so that a failed dispatch reaches
//! the caller as [`Error::Gpu`] and never as a zeroed buffer.

use std::sync::{Arc, Mutex};

use crate::error::{Error, Result};

/// What to install when no adapter is found.
pub const NO_ADAPTER_HINT: &str = "no GPU adapter found; for a software Vulkan adapter \
     (llvmpipe) install Mesa's drivers, e.g. `apt-get install mesa-vulkan-drivers`";

/// A device, its queue and what it is.
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter name, backend, driver.
    pub adapter_info: wgpu::AdapterInfo,
    lost: Arc<Mutex<Option<String>>>,
}

/// One line describing an adapter: name, device type, backend, driver.
pub fn describe_adapter(info: &wgpu::AdapterInfo) -> String {
    let driver = if info.driver_info.is_empty() {
        info.driver.clone()
    } else {
        format!("{} {}", info.driver, info.driver_info)
    };
    format!(
        "{} ({:?}, {:?}, driver {})",
        info.name, info.device_type, info.backend, driver
    )
}

fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends &= backends;
    wgpu::Instance::new(desc)
}

/// Every adapter wgpu can see, in preference order (Vulkan first, then the others).
/// The primary backends (Vulkan, Metal, DX12) are asked first; GL only when they offer none,
/// since probing EGL prints harmless but alarming `XDG_RUNTIME_DIR` errors on headless machines.
pub fn list_adapters() -> Vec<wgpu::Adapter> {
    let enumerate = |b: wgpu::Backends| pollster::block_on(instance(b).enumerate_adapters(b));
    let mut adapters = enumerate(wgpu::Backends::PRIMARY);
    if adapters.is_empty() {
        adapters = enumerate(wgpu::Backends::SECONDARY);
    }
    adapters.sort_by_key(|a| adapter_rank(&a.get_info()));
    adapters
}

/// The preference order of adapters: Vulkan first, then Metal/DX12, then the others; within
/// a backend discrete, integrated, virtual, software; then by name, driver and device id,
/// so that the order is total and every command (`run`, `bench`, `validate`, `optimize`,
/// `devices`) takes the same first adapter whatever order the drivers listed them in (a
/// bench record of one adapter is read by `auto` for the adapter it measured).
pub fn adapter_rank(info: &wgpu::AdapterInfo) -> (u8, u8, String, String, String, u32, u32) {
    let backend_rank = match info.backend {
        wgpu::Backend::Vulkan => 0,
        wgpu::Backend::Metal | wgpu::Backend::Dx12 => 1,
        _ => 2,
    };
    let type_rank = match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    (
        backend_rank,
        type_rank,
        info.name.clone(),
        info.driver.clone(),
        info.driver_info.clone(),
        info.vendor,
        info.device,
    )
}

impl GpuContext {
    /// Opens the preferred adapter ([`list_adapters`] order) with its own limits (so large
    /// sweeps get large buffers) and timestamp queries where available.
    pub fn new() -> Result<Self> {
        let adapter = list_adapters()
            .into_iter()
            .next()
            .ok_or_else(|| Error::Gpu(NO_ADAPTER_HINT.into()))?;
        Self::open(&adapter)
    }

    /// Opens a device on `adapter`.
    pub fn open(adapter: &wgpu::Adapter) -> Result<Self> {
        let info = adapter.get_info();
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ridesweep"),
            required_features: features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| Error::Gpu(format!("{}: request_device: {e}", info.name)))?;
        Ok(Self::from_parts(device, queue, info))
    }

    /// Wraps a device a caller made. Installs this context's device-lost callback (replacing
    /// any other).
    pub fn from_parts(
        device: wgpu::Device,
        queue: wgpu::Queue,
        adapter_info: wgpu::AdapterInfo,
    ) -> Self {
        let lost = Arc::new(Mutex::new(None));
        let flag = lost.clone();
        device.set_device_lost_callback(move |reason, msg| {
            if let Ok(mut l) = flag.lock() {
                *l = Some(format!("device lost ({reason:?}): {msg}"));
            }
        });
        GpuContext {
            device,
            queue,
            adapter_info,
            lost,
        }
    }

    /// One line naming the adapter.
    pub fn describe(&self) -> String {
        describe_adapter(&self.adapter_info)
    }

    /// Whether the device can write timestamps in compute passes.
    pub fn has_timestamps(&self) -> bool {
        self.device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// Err if the device was lost.
    pub fn check_lost(&self) -> Result<()> {
        match self.lost.lock().ok().and_then(|l| l.clone()) {
            Some(msg) => Err(Error::Gpu(msg)),
            None => Ok(()),
        }
    }

    /// Runs `f` inside validation, out-of-memory and internal error scopes; any error
    /// captured there (or a lost device) becomes `Err`. `what` names the work in messages.
    pub fn scoped<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        self.check_lost()?;
        let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        let errors = [
            pollster::block_on(validation.pop()),
            pollster::block_on(oom.pop()),
            pollster::block_on(internal.pop()),
        ];
        if let Some(e) = errors.into_iter().flatten().next() {
            return Err(Error::Gpu(format!("{what}: {e}")));
        }
        self.check_lost()?;
        Ok(out)
    }

    /// Waits for all submitted work.
    pub fn wait(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Gpu(format!("poll: {e}")))?;
        self.check_lost()
    }

    /// The one readback helper: copies `count` elements of `T` from the start of `src`
    /// (which needs `COPY_SRC`) and returns them. Every failure (mapping, lost device,
    /// validation) is `Err`.
    pub fn read_buffer<T: bytemuck::Pod>(
        &self,
        src: &wgpu::Buffer,
        count: usize,
    ) -> Result<Vec<T>> {
        let size = (count * std::mem::size_of::<T>()) as u64;
        if size == 0 {
            return Ok(Vec::new());
        }
        let staging = self.scoped("readback", || {
            let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("readback"),
                });
            enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
            self.queue.submit([enc.finish()]);
            staging
        })?;
        let result: Arc<Mutex<Option<std::result::Result<(), wgpu::BufferAsyncError>>>> =
            Arc::new(Mutex::new(None));
        let slot = result.clone();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            if let Ok(mut s) = slot.lock() {
                *s = Some(r);
            }
        });
        self.wait()?;
        match result.lock().ok().and_then(|mut r| r.take()) {
            Some(Ok(())) => {}
            Some(Err(e)) => return Err(Error::Gpu(format!("readback map_async: {e}"))),
            None => {
                return Err(Error::Gpu(
                    "readback: buffer mapping never completed".into(),
                ))
            }
        }
        let out = {
            let view = staging
                .get_mapped_range(..)
                .map_err(|e| Error::Gpu(format!("readback get_mapped_range: {e}")))?;
            bytemuck::cast_slice::<u8, T>(&view).to_vec()
        };
        staging.unmap();
        Ok(out)
    }

    /// A storage buffer holding `data` (usage STORAGE | COPY_DST | COPY_SRC).
    pub fn storage_buffer(&self, label: &str, data: &[u8]) -> wgpu::Buffer {
        use wgpu::util::DeviceExt;
        // A zero-size binding is invalid: pad empty data to one word.
        let pad = [0u8; 4];
        let contents = if data.is_empty() { &pad[..] } else { data };
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_DST
                    | wgpu::BufferUsages::COPY_SRC,
            })
    }

    /// Runs one compute pass in its own submission and waits for it. With `timestamps`
    /// (a pair from [`GpuContext::timestamp_queries`]) the pass's start and end ticks are
    /// written and read back: the pass's GPU time in seconds; without, `None`.
    pub fn run_pass(
        &self,
        label: &str,
        pipeline: &wgpu::ComputePipeline,
        bg: &wgpu::BindGroup,
        wg: (u32, u32, u32),
        timestamps: Option<&(wgpu::QuerySet, wgpu::Buffer)>,
    ) -> Result<Option<f64>> {
        self.scoped(label, || {
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) });
            {
                let tw = timestamps.map(|(set, _)| wgpu::ComputePassTimestampWrites {
                    query_set: set,
                    beginning_of_pass_write_index: Some(0),
                    end_of_pass_write_index: Some(1),
                });
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(label),
                    timestamp_writes: tw,
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, bg, &[]);
                pass.dispatch_workgroups(wg.0, wg.1, wg.2);
            }
            if let Some((set, resolve)) = timestamps {
                enc.resolve_query_set(set, 0..2, resolve, 0);
            }
            self.queue.submit([enc.finish()]);
        })?;
        self.wait()?;
        match timestamps {
            Some((_, resolve)) => {
                let t: Vec<u64> = self.read_buffer(resolve, 2)?;
                let period = self.queue.get_timestamp_period() as f64;
                Ok(Some(t[1].saturating_sub(t[0]) as f64 * period * 1e-9))
            }
            None => Ok(None),
        }
    }

    /// A two-entry timestamp query set (start and end of one compute pass) and the buffer
    /// its ticks resolve into.
    pub fn timestamp_queries(&self, label: &str) -> (wgpu::QuerySet, wgpu::Buffer) {
        let set = self.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some(label),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let resolve = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: 16,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        (set, resolve)
    }

    /// An uninitialised-looking (zeroed by wgpu) storage buffer of `size` bytes.
    pub fn empty_storage(&self, label: &str, size: u64) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: size.max(4),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        })
    }

    /// A compute pipeline from composed WGSL, with its automatic bind-group layout.
    pub fn pipeline(
        &self,
        label: &str,
        source: &str,
        entry: &str,
    ) -> Result<wgpu::ComputePipeline> {
        self.pipeline_with(label, source, entry, &[])
    }

    /// [`GpuContext::pipeline`] with values for the shader's `override` constants
    /// ((name, value) pairs; the others keep their WGSL defaults).
    pub fn pipeline_with(
        &self,
        label: &str,
        source: &str,
        entry: &str,
        constants: &[(&str, f64)],
    ) -> Result<wgpu::ComputePipeline> {
        // naga first: its messages name the line.
        super::validate::validate_wgsl(label, source)?;
        self.scoped(label, || {
            let module = self
                .device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(label),
                    source: wgpu::ShaderSource::Wgsl(source.into()),
                });
            self.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(label),
                    layout: None,
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants,
                        ..Default::default()
                    },
                    cache: None,
                })
        })
    }

    /// A bind group for group 0 of `pipeline` with `buffers` at bindings 0, 1, 2… Entry
    /// points get automatic layouts holding only the bindings they use: `skip` lists the
    /// binding numbers an entry point leaves out.
    pub fn bind(
        &self,
        pipeline: &wgpu::ComputePipeline,
        buffers: &[&wgpu::Buffer],
        skip: &[u32],
    ) -> Result<wgpu::BindGroup> {
        self.scoped("bind group", || {
            let entries: Vec<wgpu::BindGroupEntry> = buffers
                .iter()
                .enumerate()
                .filter(|(i, _)| !skip.contains(&(*i as u32)))
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect();
            self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipeline.get_bind_group_layout(0),
                entries: &entries,
            })
        })
    }
}
