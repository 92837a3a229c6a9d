//! No allocation in the time-step loop: the number of heap allocations of a passage does not
//! depend on its number of time steps (counted with a counting global allocator, per thread:
//! the passage runs on the test's thread, and the harness's own threads must not count).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
}

fn allocs_so_far() -> usize {
    ALLOCS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(case: &tbi_solver::Case, history: bool) -> (usize, usize) {
    let model = tbi_solver::Model::new(&case.resolve().unwrap());
    let before = allocs_so_far();
    let out = tbi_solver::simulate_model(&model, history, tbi_solver::Method::Structured).unwrap();
    (allocs_so_far() - before, out.summary.steps)
}

#[test]
fn a_passage_allocates_the_same_whatever_its_number_of_steps() {
    // rough track, a defect (event sub-steps), 5 cars; 80 m/s vs 40 m/s (twice the steps)
    let case = |v: f64| -> tbi_solver::Case {
        serde_json::from_value(serde_json::json!({
            "speed_m_s": v,
            "track": {"random": {"class": 5}, "defects": {"first_m": 10}}
        }))
        .unwrap()
    };
    for history in [false, true] {
        let (a80, s80) = allocations(&case(80.0), history);
        let (a40, s40) = allocations(&case(40.0), history);
        assert!(s40 > 2 * s80 - 100, "{s40} vs {s80} steps");
        assert_eq!(
            a40, a80,
            "history {history}: {a80} allocations for {s80} steps, {a40} for {s40} steps"
        );
    }
    event_substeps_do_not_allocate();
}

/// Part of the single test above.
fn event_substeps_do_not_allocate() {
    // no events at all vs 111 split steps with equilibrium restarts (3 defects, 20 wheels)
    let none: tbi_solver::Case =
        serde_json::from_value(serde_json::json!({"solver": {"split_events": false}})).unwrap();
    let many: tbi_solver::Case = serde_json::from_value(serde_json::json!({
        "track": {"defects": {"first_m": 0, "spacing_m": 5}}
    }))
    .unwrap();
    assert!(
        tbi_solver::Model::new(&many.resolve().unwrap())
            .events_s
            .len()
            > 100
    );
    let (a, _) = allocations(&none, false);
    let (b, _) = allocations(&many, false);
    assert_eq!(a, b, "event handling allocates: {a} vs {b}");
}

/// The batched integration allocates the same whatever its number of steps (setup per job and
/// per group of four lanes, nothing per step): 5 jobs on rough tracks with a defect, with and
/// without histories, at 80 and at 40 m/s.
#[test]
fn a_batch_allocates_the_same_whatever_its_number_of_steps() {
    let batch = |v: f64| -> Vec<tbi_solver::Params> {
        (0..5u64)
            .map(|i| {
                let c: tbi_solver::Case = serde_json::from_value(serde_json::json!({
                    "speed_m_s": v,
                    "track": {"random": {"class": 4 + i % 3, "seed": 10 + i},
                              "defects": {"first_m": 10}}
                }))
                .unwrap();
                c.resolve().unwrap()
            })
            .collect()
    };
    let count = |v: f64, history: &[bool]| -> (usize, usize) {
        let jobs = batch(v);
        let before = allocs_so_far();
        let out = tbi_solver::simulate_batch(&jobs, history).unwrap();
        let n = allocs_so_far() - before;
        (n, out[0].as_ref().unwrap().summary.steps)
    };
    for history in [&[][..], &[true, false, true][..]] {
        let (a80, s80) = count(80.0, history);
        let (a40, s40) = count(40.0, history);
        assert!(s40 > 2 * s80 - 100, "{s40} vs {s80} steps");
        assert_eq!(
            a40, a80,
            "{a80} allocations for {s80} steps, {a40} for {s40}"
        );
    }
}
