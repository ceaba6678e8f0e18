//! `render` and `render_top` must not allocate: the env renders one observation per RL step.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod common;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts calls on the current thread.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|a| a.set(a.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|a| a.get())
}

#[test]
fn rendering_does_not_allocate() {
    let scene = common::reference_scene();
    let mut r = siams_render::Rasterizer::new(80, 60);
    let mut img = vec![0u8; r.buffer_len()];
    let mut top = siams_render::Rasterizer::new(64, 64);
    let mut top_img = vec![0u8; top.buffer_len()];
    let poses = common::poses();
    let view = common::room_view();
    let before = allocations();
    for (_, cam) in &poses {
        r.render(&scene, cam, &mut img).unwrap();
    }
    top.render_top(&scene, &view, &mut top_img).unwrap();
    assert_eq!(allocations() - before, 0);
}
