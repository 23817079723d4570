//! Obtaining a device: kept apart from the code that does the work ([`crate::kernels`],
//! [`crate::evaluator`]), which only ever receives a [`Gpu`].
//!
//! Natively the instance enables Vulkan only (Mesa's lavapipe, a CPU Vulkan driver, where the
//! machine has no GPU); in the browser, WebGPU. The device is created with the adapter's own
//! limits (not wgpu's defaults), and the work code sizes its workgroups and chunks from them, so
//! that small devices (SwiftShader's WebGPU: 256 invocations per workgroup, 10 storage buffers
//! per stage) and large ones are both used within their limits.

/// A device, its queue and what the work code needs to know about it.
#[derive(Debug)]
pub struct Gpu {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
}

/// Why no device was obtained.
#[derive(Debug, Clone, PartialEq)]
pub enum GpuError {
    /// No adapter (no Vulkan driver natively, no `navigator.gpu` in the browser).
    NoAdapter(String),
    /// The adapter refused the device request.
    Device(String),
    /// The work itself failed (buffer mapping, validation, a limit the input exceeds).
    Work(String),
}

impl std::fmt::Display for GpuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GpuError::NoAdapter(e) => write!(f, "no GPU adapter: {e}"),
            GpuError::Device(e) => write!(f, "GPU device request failed: {e}"),
            GpuError::Work(e) => write!(f, "GPU work failed: {e}"),
        }
    }
}

impl std::error::Error for GpuError {}

fn backends() -> wgpu::Backends {
    if cfg!(target_arch = "wasm32") {
        wgpu::Backends::BROWSER_WEBGPU
    } else {
        wgpu::Backends::VULKAN
    }
}

fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: backends(),
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    })
}

impl Gpu {
    /// The preferred adapter (high performance: a discrete GPU before lavapipe) and a device
    /// with the adapter's limits.
    pub async fn acquire() -> Result<Gpu, GpuError> {
        let instance = instance();
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        Self::from_adapter(adapter).await
    }

    /// A device on `adapter`, with the adapter's limits.
    pub async fn from_adapter(adapter: wgpu::Adapter) -> Result<Gpu, GpuError> {
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("gls-gpu"),
                required_features: wgpu::Features::empty(),
                required_limits: limits.clone(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Gpu { device, queue, info, limits })
    }

    /// One line naming the adapter: `name (backend, device type, driver)`.
    pub fn describe(&self) -> String {
        describe(&self.info)
    }
}

/// `name (backend, device type, driver)`; browsers may hide the name ("unnamed adapter").
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    let name = if info.name.trim().is_empty() { "unnamed adapter" } else { info.name.as_str() };
    let driver = format!("{} {}", info.driver, info.driver_info);
    let driver = driver.trim();
    if driver.is_empty() {
        format!("{name} ({:?}, {:?})", info.backend, info.device_type)
    } else {
        format!("{name} ({:?}, {:?}, {driver})", info.backend, info.device_type)
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl Gpu {
    /// [`Gpu::acquire`], blocking (native only).
    pub fn acquire_blocking() -> Result<Gpu, GpuError> {
        pollster::block_on(Self::acquire())
    }

    /// A device on the first adapter whose name contains `name` (case-insensitive), e.g.
    /// "llvmpipe" for Mesa's lavapipe.
    pub fn acquire_named_blocking(name: &str) -> Result<Gpu, GpuError> {
        let want = name.to_ascii_lowercase();
        let adapters = pollster::block_on(instance().enumerate_adapters(backends()));
        let adapter = adapters
            .into_iter()
            .find(|a| a.get_info().name.to_ascii_lowercase().contains(&want))
            .ok_or_else(|| {
                GpuError::NoAdapter(format!(
                    "no adapter named like '{name}' (found: {})",
                    adapter_names().join(", ")
                ))
            })?;
        pollster::block_on(Self::from_adapter(adapter))
    }
}

/// Every adapter the instance can see (native), one line each; no `vulkaninfo` needed.
#[cfg(not(target_arch = "wasm32"))]
pub fn adapter_names() -> Vec<String> {
    pollster::block_on(instance().enumerate_adapters(backends()))
        .iter()
        .map(|a| describe(&a.get_info()))
        .collect()
}
