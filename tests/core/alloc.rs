//! A per-thread count of the bytes requested from the allocator, so that a fuzz target
//! can bound how much a parser or a validation allocates: a machine-independent measure
//! of its work that a busy test machine cannot blur. Also the most bytes a thread holds
//! at once, to check what a job's memory budget is charged for a computation.
//!
//! The whole `core` test binary allocates through [`Counting`], a thin wrapper around the
//! system allocator that adds each request's size to a thread-local counter. The counter
//! is a `const`-initialised `Cell` without destructor, so reading or bumping it never
//! allocates itself.

// The one unsafe item of the test suite: `GlobalAlloc` is an unsafe trait, and the
// wrapper only forwards every call unchanged to `System`.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static REQUESTED: Cell<usize> = const { Cell::new(0) };
    /// Bytes allocated and not yet freed by this thread (what another thread frees is
    /// not taken off), and the most of it since the last [`peak_held_by`] began.
    static HELD: Cell<(usize, usize)> = const { Cell::new((0, 0)) };
}

fn count(bytes: usize) {
    // After the thread's locals are gone (at its very end) nothing is counted.
    let _ = REQUESTED.try_with(|c| c.set(c.get().saturating_add(bytes)));
    hold(bytes as isize);
}

fn hold(bytes: isize) {
    let _ = HELD.try_with(|c| {
        let (held, peak) = c.get();
        let held = held.saturating_add_signed(bytes);
        c.set((held, peak.max(held)));
    });
}

/// The system allocator, counting the bytes each thread asks for.
pub struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(layout.size());
        // SAFETY: the caller's contract for `layout` is passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count(layout.size());
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        hold(-(layout.size() as isize));
        // SAFETY: `ptr` was allocated by `System` (every allocation goes through here).
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // A grown vector counts its whole new size: the total is the work of copying too.
        count(new_size);
        hold(-(layout.size() as isize));
        // SAFETY: as for `dealloc`, with the caller's `new_size` contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Runs `f` and returns its value with the bytes it asked the allocator for (on this
/// thread; everything the fuzz targets call runs on the calling thread).
pub fn allocated_by<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = REQUESTED.with(Cell::get);
    let value = f();
    let after = REQUESTED.with(Cell::get);
    (value, after - before)
}

/// Runs `f` and returns its value with the most bytes this thread held at once meanwhile
/// beyond what it held before.
pub fn peak_held_by<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = HELD.with(|c| {
        let (held, _) = c.get();
        c.set((held, held));
        held
    });
    let value = f();
    let (_, peak) = HELD.with(Cell::get);
    (value, peak.saturating_sub(before))
}
