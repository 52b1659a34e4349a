//! Adapter and device setup, kept apart from the renderer (which is handed a device).

use raybeat_core::error::{Error, Result};

/// A device on the software Vulkan adapter (lavapipe: `force_fallback_adapter`), or on a
/// hardware adapter when `RAYBEAT_GPU=hardware`. A missing adapter is `Error::Unavailable`
/// with what to install.
pub fn headless_device() -> Result<(wgpu::Device, wgpu::Queue)> {
    headless_device_info().map(|(d, q, _)| (d, q))
}

/// As [`headless_device`], also returning the adapter's description (for reports).
pub fn headless_device_info() -> Result<(wgpu::Device, wgpu::Queue, wgpu::AdapterInfo)> {
    let hardware = std::env::var("RAYBEAT_GPU").map(|v| v == "hardware").unwrap_or(false);
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = wgpu::Backends::VULKAN;
    let instance = wgpu::Instance::new(desc);
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::default(),
        force_fallback_adapter: !hardware,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|e| {
        Error::Unavailable(format!(
            "no Vulkan {} adapter ({e}); install the Debian packages mesa-vulkan-drivers and libvulkan1 (lavapipe)",
            if hardware { "hardware" } else { "software (fallback)" }
        ))
    })?;
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("raybeat headless"),
        required_features: wgpu::Features::empty(),
        required_limits: wgpu::Limits::default(),
        ..Default::default()
    }))
    .map_err(|e| Error::Unavailable(format!("could not open a device on {}: {e}", info.name)))?;
    Ok((device, queue, info))
}
