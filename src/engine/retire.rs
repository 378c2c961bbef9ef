//! Deferred destruction: what a frame in flight may still use is destroyed once every frame
//! slot that could use it has signalled, never by waiting for the whole device mid-frame.
//!
//! Owns: the [`Retired`] objects, each as the closure that destroys it, with the frame slots
//! it waits for. wgpu-hal does the same by submission index; with two slots, the slots that
//! were pending when the object was retired say it as well. An object retired while no slot
//! is pending is destroyed at once. At teardown, once the device is idle,
//! [`Retired::take_all`] hands back what is left.

use crate::vulkan::gpu::Gpu;

/// Destroys one retired object.
pub type Destroyer = Box<dyn FnOnce(&mut Gpu<'_>) + Send + Sync>;

/// Objects waiting for frame slots to signal.
#[derive(Default)]
pub struct Retired {
    /// Each object with the bit mask of the slots whose submissions may still use it.
    waiting: Vec<(u32, Destroyer)>,
}

impl Retired {
    /// Keeps `destroy` until every slot in `pending` (a bit per slot) has signalled; hands
    /// it back to run now when `pending` is empty.
    #[must_use = "an object handed back is destroyed by the caller, now"]
    pub fn push(&mut self, pending: u32, destroy: Destroyer) -> Option<Destroyer> {
        if pending == 0 {
            return Some(destroy);
        }
        self.waiting.push((pending, destroy));
        None
    }

    /// Slot `slot`'s last submission has finished: hands back, to run now, what waited only
    /// for it.
    #[must_use = "the objects handed back are destroyed by the caller, now"]
    pub fn signalled(&mut self, slot: usize) -> Vec<Destroyer> {
        let bit = 1u32 << slot;
        let mut ready = Vec::new();
        let mut index = 0;
        while index < self.waiting.len() {
            self.waiting[index].0 &= !bit;
            if self.waiting[index].0 == 0 {
                ready.push(self.waiting.swap_remove(index).1);
            } else {
                index += 1;
            }
        }
        ready
    }

    /// How many objects wait.
    pub fn len(&self) -> usize {
        self.waiting.len()
    }

    /// Whether none waits.
    pub fn is_empty(&self) -> bool {
        self.waiting.is_empty()
    }

    /// Everything still waiting, to destroy once the device is idle (teardown).
    pub fn take_all(&mut self) -> Vec<Destroyer> {
        self.waiting.drain(..).map(|(_, destroy)| destroy).collect()
    }
}

/// Runs each destroyer.
pub fn run(destroyers: Vec<Destroyer>, gpu: &mut Gpu<'_>) {
    for destroy in destroyers {
        destroy(gpu);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nothing() -> Destroyer {
        Box::new(|_| {})
    }

    #[test]
    fn an_object_waits_for_every_slot_that_was_pending() {
        let mut retired = Retired::default();
        assert!(retired.push(0b11, nothing()).is_none());
        assert!(retired.signalled(0).is_empty(), "slot 1 may still use it");
        assert!(
            retired.signalled(0).is_empty(),
            "slot 0 again proves nothing"
        );
        assert_eq!(retired.signalled(1).len(), 1);
        assert!(retired.take_all().is_empty());
        assert!(
            retired.push(0, nothing()).is_some(),
            "nothing pending: destroyed at once"
        );
        assert!(retired.push(0b10, nothing()).is_none());
        assert_eq!(retired.take_all().len(), 1, "teardown gets what is left");
    }
}
