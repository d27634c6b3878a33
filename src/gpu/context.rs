//! Headless device: no window, no surface. Adapter choice: `--adapter` or
//! `LIAR_ADAPTER` (case-insensitive substring of the adapter name), else a
//! real GPU first (discrete, integrated, virtual), then a software one
//! (lavapipe reports "llvmpipe").

use std::collections::HashSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use super::GpuError;

/// Longest we wait for any one submission's work before calling it a hang.
pub const SUBMIT_TIMEOUT: Duration = Duration::from_secs(120);

/// Extra time allowed for a submission that is the first to run a new
/// pipeline: llvmpipe compiles a compute shader's machine code lazily, at
/// its first dispatch, so that wait includes the compilation (Mesa 25 from
/// a cold shader cache: seconds to a minute per kernel variant on 2
/// loaded cores). The work itself still gets [`SUBMIT_TIMEOUT`].
pub const COMPILE_ALLOWANCE: Duration = Duration::from_secs(600);

pub struct GpuContext {
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Timestamp queries are available (per-pass GPU times).
    pub timestamps: bool,
    /// Largest storage binding we will create, bytes: the device's limit
    /// (lavapipe: 128 MiB), or `LIAR_MAX_STORAGE_BINDING` when that is
    /// lower (for testing the refusal path).
    pub storage_limit: u64,
    lost: Arc<Mutex<Option<String>>>,
    errors: Arc<Mutex<Vec<String>>>,
    /// Pipelines created and not yet dispatched ([`GpuContext::first_use`]).
    fresh: Mutex<HashSet<wgpu::ComputePipeline>>,
    /// A submission not yet waited for runs a pipeline for the first time.
    compiling: AtomicBool,
}

/// Mesa's Vulkan drivers (lavapipe included) print "XDG_RUNTIME_DIR is
/// invalid or not set" on headless machines without a session directory.
/// Give them a private one (mode 0700) when it is unset, once, before the
/// first instance; nothing of ours uses it.
pub fn quiet_headless_mesa() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        #[cfg(unix)]
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
            let uid = std::fs::metadata("/proc/self").map(|m| m.uid()).unwrap_or(0);
            let dir = std::env::temp_dir().join(format!("liar-gpu-runtime-{uid}"));
            let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
            let ok = std::fs::metadata(&dir).is_ok_and(|m| m.is_dir() && m.uid() == uid && m.permissions().mode() & 0o777 == 0o700);
            if ok {
                std::env::set_var("XDG_RUNTIME_DIR", &dir);
            }
        }
    });
}

fn instance() -> wgpu::Instance {
    quiet_headless_mesa();
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = wgpu::Backends::PRIMARY;
    desc.flags = wgpu::InstanceFlags::from_build_config();
    // WGPU_BACKEND, WGPU_DEBUG, WGPU_VALIDATION ... override the defaults.
    wgpu::Instance::new(desc.with_env())
}

fn rank(info: &wgpu::AdapterInfo) -> u32 {
    match info.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

/// All adapters, best first.
pub fn adapters() -> Vec<wgpu::Adapter> {
    let mut list = pollster::block_on(instance().enumerate_adapters(wgpu::Backends::all()));
    list.sort_by_key(|a| rank(&a.get_info()));
    list
}

/// The adapter filter in force: the argument, else `LIAR_ADAPTER`.
pub fn adapter_filter(arg: Option<&str>) -> Option<String> {
    arg.map(str::to_string).or_else(|| std::env::var("LIAR_ADAPTER").ok()).filter(|s| !s.is_empty())
}

/// The adapter `--backend auto` would consider first, if any.
pub fn best_adapter() -> Option<wgpu::AdapterInfo> {
    adapters().first().map(|a| a.get_info())
}

pub fn choose_adapter(filter: Option<&str>) -> Result<wgpu::Adapter, GpuError> {
    let list = adapters();
    if list.is_empty() {
        return Err(GpuError::NoAdapter);
    }
    match filter {
        None => Ok(list.into_iter().next().unwrap()),
        Some(f) => {
            let names: Vec<String> = list.iter().map(|a| a.get_info().name).collect();
            let lower = f.to_lowercase();
            list.into_iter()
                .find(|a| a.get_info().name.to_lowercase().contains(&lower))
                .ok_or(GpuError::NoMatch { filter: f.to_string(), found: names.join(", ") })
        }
    }
}

impl GpuContext {
    /// Opens a device on the chosen adapter, with the adapter's own limits
    /// (so the 128 MiB storage bindings of lavapipe, or more on real GPUs).
    pub fn new(filter: Option<&str>) -> Result<Self, GpuError> {
        Self::with_features(filter, wgpu::Features::empty())
    }

    /// [`GpuContext::new`] with `extra` features on top (the renderer asks
    /// for none; `benches/ray_query_probe.rs` asks for wgpu's experimental
    /// ray queries). Fails when the adapter lacks one of them.
    pub fn with_features(filter: Option<&str>, extra: wgpu::Features) -> Result<Self, GpuError> {
        let adapter = choose_adapter(filter)?;
        let info = adapter.get_info();
        let missing = extra - adapter.features();
        if !missing.is_empty() {
            return Err(GpuError::Device(format!("{} lacks {missing:?}", info.name)));
        }
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let mut features = extra;
        if timestamps {
            features |= wgpu::Features::TIMESTAMP_QUERY;
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("liar-gpu"),
            required_features: features,
            required_limits: adapter.limits(),
            experimental_features: if !extra.is_empty() {
                // SAFETY: only a caller that asks for extra features gets
                // wgpu's experimental ones (whose APIs may have bugs); the
                // renderer asks for none.
                unsafe { wgpu::ExperimentalFeatures::enabled() }
            } else {
                wgpu::ExperimentalFeatures::disabled()
            },
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        let lost = Arc::new(Mutex::new(None));
        let errors = Arc::new(Mutex::new(Vec::new()));
        {
            let lost = lost.clone();
            device.set_device_lost_callback(move |reason, msg| {
                if reason != wgpu::DeviceLostReason::Destroyed {
                    *lost.lock().unwrap() = Some(format!("{reason:?}: {msg}"));
                }
            });
            let errors = errors.clone();
            device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| errors.lock().unwrap().push(e.to_string())));
        }
        let mut storage_limit = device.limits().max_storage_buffer_binding_size as u64;
        // A lower limit for testing the refusal path (bytes).
        if let Some(l) = std::env::var("LIAR_MAX_STORAGE_BINDING").ok().and_then(|v| v.parse::<u64>().ok()) {
            storage_limit = storage_limit.min(l);
        }
        Ok(Self { adapter, device, queue, info, timestamps, storage_limit, lost, errors, fresh: Mutex::new(HashSet::new()), compiling: AtomicBool::new(false) })
    }

    /// Fails with the first validation error or device loss seen so far.
    pub fn check(&self) -> Result<(), GpuError> {
        if let Some(reason) = self.lost.lock().unwrap().clone() {
            return Err(GpuError::Lost(reason));
        }
        if let Some(e) = self.errors.lock().unwrap().first() {
            return Err(GpuError::Validation(e.clone()));
        }
        Ok(())
    }

    /// Notes that `pipeline` is about to be recorded into a submission:
    /// the first time, that submission's wait gets [`COMPILE_ALLOWANCE`]
    /// on top of [`SUBMIT_TIMEOUT`]. Every `set_pipeline` goes through here.
    pub fn first_use(&self, pipeline: &wgpu::ComputePipeline) {
        if self.fresh.lock().unwrap().remove(pipeline) {
            self.compiling.store(true, Ordering::Relaxed);
        }
    }

    /// Waits for `submission`, at most [`SUBMIT_TIMEOUT`] (plus
    /// [`COMPILE_ALLOWANCE`] when it is the first to run a pipeline).
    pub fn wait(&self, submission: wgpu::SubmissionIndex, what: &str) -> Result<(), GpuError> {
        let compiling = self.compiling.swap(false, Ordering::Relaxed);
        let timeout = if compiling { SUBMIT_TIMEOUT + COMPILE_ALLOWANCE } else { SUBMIT_TIMEOUT };
        let r = self.device.poll(wgpu::PollType::Wait { submission_index: Some(submission), timeout: Some(timeout) });
        self.check()?;
        match r {
            Ok(_) => Ok(()),
            Err(wgpu::PollError::Timeout) => Err(GpuError::Timeout { what: what.to_string(), seconds: timeout.as_secs() }),
            Err(e) => Err(GpuError::Lost(e.to_string())),
        }
    }

    /// The adapter and its driver with version, as benches and summaries
    /// name the device: "llvmpipe (LLVM 15.0.6, 256 bits), Mesa 25.0.7-2~bpo12+1 (LLVM 15.0.6)".
    pub fn device_label(&self) -> String {
        device_label(&self.info)
    }

    pub fn max_storage_binding(&self) -> u64 {
        self.storage_limit
    }

    /// Compiles `wgsl` once and creates a compute pipeline per entry point,
    /// turning shader errors into `GpuError`.
    pub fn pipelines(
        &self,
        label: &str,
        wgsl: &str,
        entries: &[&str],
        layout: &wgpu::PipelineLayout,
    ) -> Result<Vec<wgpu::ComputePipeline>, GpuError> {
        let pipelines = create_pipelines(&self.device, label, wgsl, entries, layout)?;
        self.fresh.lock().unwrap().extend(pipelines.iter().cloned());
        Ok(pipelines)
    }

    /// [`GpuContext::pipelines`] on a thread of its own, so that the
    /// caller can go on (submit work, create other pipelines) while the
    /// driver compiles: lavapipe takes a third of a second for the photon
    /// gather's shader even from a warm shader cache. [`GpuContext::join`]
    /// waits for them.
    pub fn pipelines_in_background(&self, label: &str, wgsl: String, entries: &[&str], layout: &wgpu::PipelineLayout) -> PendingPipelines {
        let (device, layout, label) = (self.device.clone(), layout.clone(), label.to_string());
        let entries: Vec<String> = entries.iter().map(|e| e.to_string()).collect();
        PendingPipelines(std::thread::spawn(move || {
            let entries: Vec<&str> = entries.iter().map(String::as_str).collect();
            create_pipelines(&device, &label, &wgsl, &entries, &layout)
        }))
    }

    /// The pipelines of [`GpuContext::pipelines_in_background`], once created.
    pub fn join(&self, pending: PendingPipelines) -> Result<Vec<wgpu::ComputePipeline>, GpuError> {
        let pipelines = pending.wait()?;
        self.fresh.lock().unwrap().extend(pipelines.iter().cloned());
        Ok(pipelines)
    }
}

/// Pipelines being created on a thread of their own.
pub struct PendingPipelines(std::thread::JoinHandle<Result<Vec<wgpu::ComputePipeline>, GpuError>>);

impl PendingPipelines {
    /// Waits for the thread (its panic resumed here); [`GpuContext::join`]
    /// registers what it made.
    fn wait(self) -> Result<Vec<wgpu::ComputePipeline>, GpuError> {
        self.0.join().unwrap_or_else(|e| std::panic::resume_unwind(e))
    }

    /// Waits for the thread and drops what it made (never panics: for
    /// `Drop`).
    pub fn discard(self) {
        let _ = self.0.join();
    }
}

/// One shader module of `wgsl`, a pipeline per entry point. wgpu's error
/// scopes are per thread, so this may run on any.
fn create_pipelines(device: &wgpu::Device, label: &str, wgsl: &str, entries: &[&str], layout: &wgpu::PipelineLayout) -> Result<Vec<wgpu::ComputePipeline>, GpuError> {
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some(label), source: wgpu::ShaderSource::Wgsl(wgsl.into()) });
    let pipelines: Vec<wgpu::ComputePipeline> = entries
        .iter()
        .map(|entry| {
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(layout),
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            })
        })
        .collect();
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Validation(format!("{label}: {e}")));
    }
    Ok(pipelines)
}

/// See [`GpuContext::device_label`].
pub fn device_label(info: &wgpu::AdapterInfo) -> String {
    if info.driver_info.is_empty() {
        info.name.clone()
    } else {
        format!("{}, {}", info.name, info.driver_info)
    }
}

/// `liar-gpu info`: every adapter, the chosen one, its limits and features.
pub fn adapter_report(filter: Option<&str>) -> String {
    let list = adapters();
    let mut s = String::new();
    if list.is_empty() {
        s += &format!("no GPU adapters found\n{}\n", GpuError::NoAdapter);
        return s;
    }
    s += "adapters (best first):\n";
    for a in &list {
        let i = a.get_info();
        s += &format!("  {} [{:?}, {:?}, driver {} {}]\n", i.name, i.device_type, i.backend, i.driver, i.driver_info);
    }
    match choose_adapter(filter) {
        Err(e) => s += &format!("chosen: none ({e})\n"),
        Ok(a) => {
            let i = a.get_info();
            let l = a.limits();
            s += &format!("chosen: {} ({:?})\n", i.name, i.backend);
            s += &format!("driver: {} {}\n", i.driver, i.driver_info);
            if let Some(icd) = std::env::var_os("VK_ICD_FILENAMES").or_else(|| std::env::var_os("VK_DRIVER_FILES")) {
                s += &format!("Vulkan drivers from: {}\n", icd.to_string_lossy());
            }
            s += &format!(
                "limits: max_storage_buffer_binding_size {} B ({} MiB), max_buffer_size {} MiB, max_storage_buffers_per_shader_stage {}, \
                 max_uniform_buffer_binding_size {} B, max_compute_workgroups_per_dimension {}, max_compute_invocations_per_workgroup {}\n",
                l.max_storage_buffer_binding_size,
                l.max_storage_buffer_binding_size >> 20,
                l.max_buffer_size >> 20,
                l.max_storage_buffers_per_shader_stage,
                l.max_uniform_buffer_binding_size,
                l.max_compute_workgroups_per_dimension,
                l.max_compute_invocations_per_workgroup
            );
            let names: Vec<String> = a.features().iter_names().map(|(n, _)| n.to_lowercase().replace('_', "-")).collect();
            s += &format!("features: {}\n", names.join(", "));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    /// Every `set_pipeline` in the GPU backend is preceded by
    /// `ctx.first_use(..)` of the same pipeline, so that the first
    /// submission to run it gets the compile allowance.
    #[test]
    fn every_set_pipeline_is_noted_as_first_use() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/gpu");
        let mut sites = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let text = std::fs::read_to_string(&path).unwrap();
            // The code, not this test.
            let code = text.split("#[cfg(test)]").next().unwrap();
            let lines: Vec<&str> = code.lines().collect();
            for (i, line) in lines.iter().enumerate() {
                let Some(at) = line.find("pass.set_pipeline(") else { continue };
                sites += 1;
                let arg = &line[at + "pass.set_pipeline(".len()..];
                let prev = if i > 0 { lines[i - 1].trim() } else { "" };
                assert!(
                    prev.starts_with("ctx.first_use(") && prev[..prev.len() - 1].ends_with(arg.trim_end_matches(';')),
                    "{}:{}: `{}` is not preceded by ctx.first_use of the same pipeline",
                    path.display(),
                    i + 1,
                    line.trim()
                );
            }
        }
        assert!(sites >= 5, "found only {sites} set_pipeline sites");
    }
}
