//! Live-handle registries: the only place a C handle (fmi2Component, fmi2FMUstate) becomes
//! a reference. A handle is not a pointer but an opaque number, slot index and generation,
//! that is never given out twice; it is checked against its slot without touching any
//! memory that may have been freed. So a freed handle stays refused after its slot (or
//! the memory it pointed to) is reused, a double free is a no-op, and a handle of another
//! library (each FMU's library has its own registries) or a made-up value is refused.
//!
//! The slots are a fixed static table (no heap, so nothing is left behind at dlclose);
//! looking a handle up is an index, one atomic load and a compare.

use std::marker::PhantomData;
use std::sync::atomic::{AtomicPtr, AtomicU32, AtomicU64, Ordering};
use std::sync::Mutex;

/// Bits of a handle that hold the slot index; the rest hold the generation.
const INDEX_BITS: u32 = 20;
const INDEX_MASK: u64 = (1 << INDEX_BITS) - 1;
const GENERATION_MASK: u64 = (1 << (64 - INDEX_BITS)) - 1;

struct Slot {
    /// The generation of the handle that owns the slot; 0 while the slot is free.
    tag: AtomicU64,
    ptr: AtomicPtr<()>,
    /// The handle of the instance an FMU state belongs to (0 for instances).
    owner: AtomicU64,
    /// Next free slot plus one, 0 for none (only read and written under the free-list
    /// lock). Slot numbers are stored plus one so that an empty registry is all zero
    /// bytes: the tables go to .bss instead of megabytes of zeros in the library's file.
    next: AtomicU32,
}

#[allow(clippy::declare_interior_mutable_const)] // only used as an array initializer
const EMPTY: Slot = Slot {
    tag: AtomicU64::new(0),
    ptr: AtomicPtr::new(std::ptr::null_mut()),
    owner: AtomicU64::new(0),
    next: AtomicU32::new(0),
};

struct FreeList {
    /// Most recently freed slot plus one, 0 for none.
    head: u32,
    /// Slots below this index have been used at least once.
    high: u32,
    /// The last generation given out (0: not yet seeded).
    generation: u64,
}

/// A table of at most N live objects of type T, each owned by the registry from `insert`
/// to `remove` (as a `Box<T>`).
pub struct Registry<T, const N: usize> {
    slots: [Slot; N],
    free: Mutex<FreeList>,
    _owns: PhantomData<Box<T>>,
}

// SAFETY: the registry only hands out a T through the handle that owns it, and the slot
// bookkeeping is atomic or under the lock. The objects are not Send in Rust's sense (an
// instance holds the importer's logger environment pointer), but FMI lets an importer
// move an instance between threads as long as one thread at a time calls it: that
// contract, not the type system, is what makes sharing the table sound.
unsafe impl<T, const N: usize> Sync for Registry<T, N> {}

impl<T, const N: usize> Registry<T, N> {
    pub const fn new() -> Self {
        assert!(N as u64 <= INDEX_MASK);
        Registry {
            slots: [EMPTY; N],
            free: Mutex::new(FreeList {
                head: 0,
                high: 0,
                generation: 0,
            }),
            _owns: PhantomData,
        }
    }

    /// How many objects the registry can hold at once.
    pub const fn capacity(&self) -> usize {
        N
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, FreeList> {
        // A panic never happens under the lock; if it did, the list is still consistent.
        self.free.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Generations start at a point derived from this registry's address, so two
    /// libraries in one process (each with its own registry) give out different handles.
    fn first_generation(&self) -> u64 {
        let a = self as *const Self as u64;
        (a >> 4).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (INDEX_BITS + 8)
    }

    /// Stores `value` and returns its handle, or gives the value back when all N slots
    /// are in use. `owner` is recorded for `owned_by` (0 for none).
    pub fn insert(&self, value: Box<T>, owner: u64) -> Result<u64, Box<T>> {
        let mut list = self.lock();
        let index = if list.head != 0 {
            let i = list.head - 1;
            list.head = self.slots[i as usize].next.load(Ordering::Relaxed);
            i
        } else if (list.high as usize) < N {
            list.high += 1;
            list.high - 1
        } else {
            return Err(value);
        };
        if list.generation == 0 {
            list.generation = self.first_generation();
        }
        list.generation = (list.generation + 1) & GENERATION_MASK;
        if list.generation == 0 {
            list.generation = 1;
        }
        let slot = &self.slots[index as usize];
        slot.ptr
            .store(Box::into_raw(value) as *mut (), Ordering::Relaxed);
        slot.owner.store(owner, Ordering::Relaxed);
        slot.tag.store(list.generation, Ordering::Release);
        Ok(list.generation << INDEX_BITS | index as u64)
    }

    fn slot(&self, handle: u64) -> Option<&Slot> {
        let slot = self.slots.get((handle & INDEX_MASK) as usize)?;
        let generation = handle >> INDEX_BITS;
        (generation != 0 && slot.tag.load(Ordering::Acquire) == generation).then_some(slot)
    }

    /// Whether `handle` is live, and if `owner` is given, belongs to it.
    #[cfg(test)]
    pub fn is_live(&self, handle: u64, owner: Option<u64>) -> bool {
        self.slot(handle)
            .is_some_and(|s| owner.is_none_or(|o| s.owner.load(Ordering::Relaxed) == o))
    }

    /// The object behind a live handle.
    ///
    /// # Safety
    /// The caller must not hold another reference to the same object, and no other thread
    /// may use or remove the same handle meanwhile (FMI: one call at a time per instance).
    #[allow(clippy::mut_from_ref)] // the registry owns T; exclusivity is the caller's contract
    pub unsafe fn get(&self, handle: u64) -> Option<&mut T> {
        let slot = self.slot(handle)?;
        // SAFETY: the tag matched, so the slot still owns the box `insert` stored.
        Some(&mut *(slot.ptr.load(Ordering::Relaxed) as *mut T))
    }

    /// The object behind a live handle recorded with `owner`: Err(true) if the handle is
    /// live but another owner's, Err(false) if it is not live.
    ///
    /// # Safety
    /// As `get`; in addition, only calls on `owner` use or remove objects it owns.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn get_owned(&self, handle: u64, owner: u64) -> Result<&mut T, bool> {
        let slot = self.slot(handle).ok_or(false)?;
        if slot.owner.load(Ordering::Relaxed) != owner {
            return Err(true);
        }
        // SAFETY: as `get`; the owner's calls, one at a time, are the only users.
        Ok(&mut *(slot.ptr.load(Ordering::Relaxed) as *mut T))
    }

    /// Takes the object out; None if the handle is not live (already removed, never
    /// given out, or of another registry). Exactly one of concurrent removals wins.
    pub fn remove(&self, handle: u64) -> Option<Box<T>> {
        let slot = self.slot(handle)?;
        let generation = handle >> INDEX_BITS;
        slot.tag
            .compare_exchange(generation, 0, Ordering::AcqRel, Ordering::Relaxed)
            .ok()?;
        let ptr = slot.ptr.swap(std::ptr::null_mut(), Ordering::Relaxed) as *mut T;
        let mut list = self.lock();
        let index = (handle & INDEX_MASK) as u32;
        slot.next.store(list.head, Ordering::Relaxed);
        list.head = index + 1;
        drop(list);
        // SAFETY: the pointer came from Box::into_raw in `insert`, and the successful
        // compare-exchange made this call its only taker.
        Some(unsafe { Box::from_raw(ptr) })
    }

    /// Removes every object recorded with `owner`.
    pub fn remove_owned_by(&self, owner: u64) -> Vec<Box<T>> {
        let high = self.lock().high as usize;
        let mut out = Vec::new();
        for (i, slot) in self.slots[..high].iter().enumerate() {
            let generation = slot.tag.load(Ordering::Acquire);
            if generation != 0 && slot.owner.load(Ordering::Relaxed) == owner {
                out.extend(self.remove(generation << INDEX_BITS | i as u64));
            }
        }
        out
    }
}

impl<T, const N: usize> Default for Registry<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_removed_handle_stays_refused_after_its_slot_is_reused() {
        let r: Registry<u32, 4> = Registry::new();
        let a = r.insert(Box::new(1), 0).unwrap();
        assert_eq!(*r.remove(a).unwrap(), 1);
        let b = r.insert(Box::new(2), 0).unwrap();
        assert_eq!(a & INDEX_MASK, b & INDEX_MASK, "the slot is reused");
        assert_ne!(a, b);
        assert!(unsafe { r.get(a) }.is_none());
        assert!(r.remove(a).is_none(), "double remove is a no-op");
        assert_eq!(unsafe { r.get(b) }.copied(), Some(2));
    }

    #[test]
    fn full_registry_gives_the_value_back_and_garbage_is_refused() {
        let r: Registry<u32, 2> = Registry::new();
        let h: Vec<u64> = (0..2).map(|i| r.insert(Box::new(i), 7).unwrap()).collect();
        assert_eq!(r.insert(Box::new(9), 0).map_err(|b| *b), Err(9));
        for bad in [0, 1, u64::MAX, h[0] ^ (1 << 40), h[1] + 5] {
            assert!(unsafe { r.get(bad) }.is_none(), "{bad:#x}");
        }
        assert!(r.is_live(h[1], Some(7)) && !r.is_live(h[1], Some(8)));
        assert_eq!(r.remove_owned_by(7).len(), 2);
        assert!(!r.is_live(h[0], None));
    }

    #[test]
    fn two_registries_give_different_handles() {
        let (a, b): (Registry<u8, 2>, Registry<u8, 2>) = (Registry::new(), Registry::new());
        let (ha, hb) = (
            a.insert(Box::new(0), 0).unwrap(),
            b.insert(Box::new(0), 0).unwrap(),
        );
        assert_ne!(ha, hb);
        assert!(unsafe { b.get(ha) }.is_none());
    }
}
