//! A `VkPipelineCache` kept in a file between runs.
//!
//! Owns: one `VkPipelineCache`. Its [`Destroy::destroy`] saves it (when it changed) and
//! destroys it; it must outlive every pipeline creation that uses it, and go before the device.
//!
//! The driver may reuse compiled pipelines from the cache's data on the next run. Lavapipe
//! 22.x returns only the header (its cache is a stub), so the file stays 32 bytes there; Mesa's
//! own on-disk shader cache (`~/.cache/mesa_shader_cache`) is what saves time on this driver.

use std::io::Write;
use std::path::{Path, PathBuf};

use ash::vk;

use crate::error::{Result, VkContext};
use crate::output::{self, Permissions};
use crate::vulkan::device::DeviceInfo;
use crate::vulkan::gpu::{Destroy, Gpu, Live};

/// The pipeline cache and where it is saved.
pub struct PipelineCache {
    /// The handle passed to `vkCreateGraphicsPipelines`.
    pub cache: vk::PipelineCache,
    path: Option<PathBuf>,
    loaded: Vec<u8>,
    live: Live,
}

/// The file for this device inside `dir`: `pipeline-cache-VENDOR-DEVICE.bin`.
pub fn file_for(dir: &Path, info: &DeviceInfo) -> PathBuf {
    let (vendor, device, _) = info.cache_identity;
    dir.join(format!("pipeline-cache-{vendor:04x}-{device:04x}.bin"))
}

/// Whether `data` starts with a version-one header written for this very device and driver
/// (the check the spec asks applications to make before handing old data to a driver).
pub fn header_matches(data: &[u8], info: &DeviceInfo) -> bool {
    let word = |at: usize| {
        data.get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (vendor, device, uuid) = info.cache_identity;
    word(0).is_some_and(|length| length >= 32)
        && word(4) == Some(vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32)
        && word(8) == Some(vendor)
        && word(12) == Some(device)
        && data.get(16..32) == Some(&uuid[..])
}

impl PipelineCache {
    /// Creates the cache, seeded from `path` when that file exists and matches this device.
    /// A missing, unreadable or foreign file just means an empty cache.
    pub fn new(device: &ash::Device, info: &DeviceInfo, path: Option<PathBuf>) -> Result<Self> {
        let loaded = path
            .as_deref()
            .and_then(|p| std::fs::read(p).ok())
            .filter(|data| header_matches(data, info))
            .unwrap_or_default();
        let create_info = vk::PipelineCacheCreateInfo::default().initial_data(&loaded);
        // SAFETY: the initial data carries this device's header (checked above) or is empty.
        let cache = unsafe { device.create_pipeline_cache(&create_info, None) }
            .vk("vkCreatePipelineCache")?;
        Ok(Self {
            cache,
            path,
            loaded,
            live: Live::new("PipelineCache"),
        })
    }

    /// Writes the cache's data to its file if it changed: into a temporary file beside it,
    /// renamed over it once written, so that another run starting meanwhile reads the old
    /// file or the new one, never half of one. A failed save leaves no temporary file.
    fn save(&self, device: &ash::Device) -> std::io::Result<()> {
        let Some(path) = &self.path else {
            return Ok(());
        };
        // SAFETY: the cache is alive; no pipeline is being created from it concurrently.
        let data = unsafe { device.get_pipeline_cache_data(self.cache) }
            .map_err(|result| std::io::Error::other(format!("vkGetPipelineCacheData: {result}")))?;
        if data == self.loaded {
            return Ok(());
        }
        std::fs::create_dir_all(output::folder_of(path))?;
        let mut file = output::temporary_beside(path, Permissions::Private)?;
        file.write_all(&data)?;
        file.persist(path).map_err(|e| e.error)?;
        Ok(())
    }
}

impl Destroy for PipelineCache {
    /// Saves (best effort: a cache that cannot be written is only a missed speed-up), then
    /// destroys the cache.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        if let Err(error) = self.save(gpu.device) {
            log::warn!("pipeline cache not saved: {error}");
        }
        // SAFETY: the caller keeps `Destroy`'s contract: no pipeline creation is in progress.
        unsafe { gpu.device.destroy_pipeline_cache(self.cache, None) };
        self.live.destroyed();
    }
}
