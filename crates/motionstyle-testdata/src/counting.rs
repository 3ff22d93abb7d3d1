//! Counting allocations, so that tests can measure the work of a call without timing it (tests run in parallel
//! threads; each counts its own).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// A global allocator that forwards to the system's and counts, per thread, the allocations made and the bytes
/// asked for. A test binary installs it with
/// `#[global_allocator] static ALLOCATOR: motionstyle_testdata::counting::Counting = motionstyle_testdata::counting::Counting;`
/// and [`measure`]s calls with it.
pub struct Counting;

thread_local! {
    /// (allocations, bytes) of this thread so far. `const`-initialised without destructor: using it from the
    /// allocator allocates nothing.
    static COUNT: Cell<(usize, usize)> = const { Cell::new((0, 0)) };
}

fn record(bytes: usize) {
    // `try_with`: a thread being torn down may still free and allocate.
    let _ = COUNT.try_with(|c| {
        let (n, b) = c.get();
        c.set((n + 1, b + bytes));
    });
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counting touches no allocation.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        // SAFETY: the caller's contract for `alloc`, passed on.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        // SAFETY: as `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        record(new_size);
        // SAFETY: the caller's contract for `realloc`, passed on.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract for `dealloc`, passed on.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Runs `f` and returns its result with the allocations and bytes it asked for on this thread (0 and 0 unless the
/// binary's global allocator is [`Counting`]).
pub fn measure<T>(f: impl FnOnce() -> T) -> (T, usize, usize) {
    let before = COUNT.with(Cell::get);
    let out = f();
    let after = COUNT.with(Cell::get);
    (out, after.0 - before.0, after.1 - before.1)
}
