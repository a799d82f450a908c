//! The time step allocates nothing once its buffers are warm: every work array is kept between
//! steps. A counting global allocator checks it for each integrator, with regularisation and
//! reordering active. The pool has one thread so that the count is deterministic: with more, the
//! pool's own work-stealing deques may still grow now and then, which is rayon's memory, not the
//! step's. Only that thread's allocations count (the test harness's own threads allocate when
//! they please: under load one did, inside a measured window).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use tisphi::scenes::{build, parse_scene};

struct Counting;

thread_local! {
    /// Whether this thread's allocations are counted.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

/// Whether the calling thread is being counted (not while its thread-locals are torn down).
fn counted() -> bool {
    COUNTING.try_with(Cell::get).unwrap_or(false)
}

/// Counts (or stops counting) the calling thread's allocations.
fn count_here(on: bool) {
    COUNTING.with(|c| c.set(on));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if counted() {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if counted() {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn steps_allocate_nothing_after_warm_up() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        for (scene_text, dim, spacing) in [
            (include_str!("../scenes/column_collapse.toml"), 2, 0.01),
            (include_str!("../scenes/column_collapse_3d.toml"), 3, 0.02),
            (include_str!("../scenes/dambreak.toml"), 2, 0.1),
            (include_str!("../scenes/dambreak_3d.toml"), 3, 0.2),
            (include_str!("../scenes/plate_drag.toml"), 2, 0.004),
            (include_str!("../scenes/cylinder_drop.toml"), 2, 0.005),
        ] {
            for integrator in ["symplectic_euler", "leap_frog", "rk4", "verlet"] {
                let overrides = vec![
                    format!("simulation.spacing={spacing}"),
                    format!("simulation.integrator={integrator}"),
                    "stabilisation.regularisation.every=2".to_string(),
                ];
                let scene = parse_scene(scene_text, &overrides).unwrap();
                let allocations = if dim == 2 {
                    count_step_allocations::<2>(&scene)
                } else {
                    count_step_allocations::<3>(&scene)
                };
                assert_eq!(
                    allocations, 0,
                    "{dim}D {integrator} allocated {allocations} times"
                );
            }
        }
        // Sleeping material (most of the bed asleep after a few steps at these thresholds, the
        // ball about the moving plate kept awake): the sleep pass keeps its work arrays too.
        for integrator in ["leap_frog", "verlet"] {
            let overrides = vec![
                "simulation.spacing=0.004".to_string(),
                format!("simulation.integrator={integrator}"),
                "stabilisation.regularisation.every=2".to_string(),
                "sleep.enabled=true".to_string(),
                "sleep.speed=0.01".to_string(),
                "sleep.settle_time=1e-5".to_string(),
                "sleep.body_zone=1".to_string(),
            ];
            let scene = parse_scene(include_str!("../scenes/plate_drag.toml"), &overrides).unwrap();
            let allocations = count_step_allocations::<2>(&scene);
            assert_eq!(
                allocations, 0,
                "sleeping {integrator} allocated {allocations} times"
            );
        }
    });
}

fn count_step_allocations<const D: usize>(scene: &tisphi::scenes::Scene) -> usize {
    let mut sim = build::<D>(scene).simulation;
    // The first step sizes the work arrays: the counter must see that.
    ALLOCATIONS.store(0, Ordering::Relaxed);
    count_here(true);
    sim.step().unwrap();
    count_here(false);
    assert!(
        ALLOCATIONS.load(Ordering::Relaxed) > 0,
        "the counter sees nothing"
    );
    // Warm-up: lazily sized buffers (regularisation) grow here.
    for _ in 0..5 {
        sim.step().unwrap();
    }
    ALLOCATIONS.store(0, Ordering::Relaxed);
    count_here(true);
    for _ in 0..20 {
        sim.step().unwrap();
    }
    count_here(false);
    ALLOCATIONS.load(Ordering::Relaxed)
}
