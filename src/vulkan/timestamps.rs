//! GPU timestamps around each frame.
//!
//! Owns: one `VkQueryPool` of type TIMESTAMP with two queries per slot (start, end).
//! Destroyed through [`Destroy`].
//!
//! A timestamp is the GPU's clock when all earlier work in the queue reached a pipeline
//! stage; the difference of two, times `timestampPeriod` (ns per tick), is how long the GPU
//! spent in between. On lavapipe the period is 1 ns from the CPU clock, and a timestamp
//! written after the draw forces the tiles to be rasterised at that point (LAVAPIPE.md).

use ash::vk;

use crate::error::{Result, VkContext};
use crate::vulkan::device::Device;
use crate::vulkan::gpu::{Destroy, Gpu, Live};

/// Where a frame's start timestamp goes: a query of a TIMESTAMP pool, already reset.
#[derive(Clone, Copy, Debug)]
pub struct StartTimestamp {
    /// The pool.
    pub pool: vk::QueryPool,
    /// The query's index in it.
    pub query: u32,
}

impl StartTimestamp {
    /// Records the timestamp at TOP_OF_PIPE: when the commands before it have started.
    pub fn record(self, device: &ash::Device, cmd: vk::CommandBuffer) {
        // SAFETY: cmd is recording; the query was reset earlier in the same command buffer.
        unsafe {
            device.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::TOP_OF_PIPE,
                self.pool,
                self.query,
            );
        }
    }
}

/// A query pool for `slots` start/end pairs.
pub struct Timestamps {
    pool: vk::QueryPool,
    period_ns: f64,
    mask: u64,
    live: Live,
}

impl Timestamps {
    /// A pool for `device`'s queue (its family's `timestampValidBits`, the device's
    /// `timestampPeriod`); `None` when that family writes no timestamps (0 valid bits).
    pub fn new(device: &Device, slots: u32) -> Result<Option<Self>> {
        let (period_ns, valid_bits) = (
            device.info.timestamp_period,
            device.info.timestamp_valid_bits,
        );
        if valid_bits == 0 {
            return Ok(None);
        }
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(2 * slots);
        // SAFETY: `device` is a live VkDevice; the create-info is a local with no pointers.
        let pool =
            unsafe { device.device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        let mask = if valid_bits >= 64 {
            u64::MAX
        } else {
            (1u64 << valid_bits) - 1
        };
        Ok(Some(Self {
            pool,
            period_ns: f64::from(period_ns),
            mask,
            live: Live::new("Timestamps"),
        }))
    }

    /// Records the reset of `slot`'s two queries and returns the start query, for
    /// [`crate::vulkan::draw::record_draw`] to write (at TOP_OF_PIPE) after its layout
    /// barriers. Must come first in the command buffer, outside any rendering. Written before
    /// the barriers, on lavapipe the timestamp would land in a binned scene of its own that the
    /// barrier flushes: ~0.2 ms more per frame, a fifth of a clear-only frame
    /// (measured on lavapipe).
    pub fn record_reset(
        &self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        slot: u32,
    ) -> StartTimestamp {
        // SAFETY: cmd is recording and outside rendering; the queries belong to this pool.
        unsafe { device.cmd_reset_query_pool(cmd, self.pool, 2 * slot, 2) };
        StartTimestamp {
            pool: self.pool,
            query: 2 * slot,
        }
    }

    /// Records the end timestamp: when everything before it has completely finished.
    pub fn record_end(&self, device: &ash::Device, cmd: vk::CommandBuffer, slot: u32) {
        // SAFETY: cmd is recording; the query was reset by record_reset in the same buffer.
        unsafe {
            device.cmd_write_timestamp2(
                cmd,
                vk::PipelineStageFlags2::ALL_COMMANDS,
                self.pool,
                2 * slot + 1,
            );
        }
    }

    /// The GPU time of `slot`'s last frame in milliseconds. Call after its fence signalled.
    pub fn read_ms(&self, device: &ash::Device, slot: u32) -> Result<f64> {
        let mut ticks = [0u64; 2];
        // SAFETY: both queries were written by a submission whose fence the caller waited for;
        // WAIT makes the call block (briefly) until the results are available.
        unsafe {
            device.get_query_pool_results(
                self.pool,
                2 * slot,
                &mut ticks,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .vk("vkGetQueryPoolResults")?;
        let elapsed = (ticks[1] & self.mask).wrapping_sub(ticks[0] & self.mask) & self.mask;
        Ok(elapsed as f64 * self.period_ns / 1e6)
    }
}

impl Destroy for Timestamps {
    /// Destroys the query pool.
    unsafe fn destroy(self, gpu: &mut Gpu<'_>) {
        // SAFETY: the caller keeps `Destroy`'s contract: no pending submission uses the pool.
        unsafe { gpu.device.destroy_query_pool(self.pool, None) };
        self.live.destroyed();
    }
}
