//! Guards "no heap allocation in the evaluation functions": a counting global allocator sees
//! no allocation while the generated ESTM's functions run, typed or through the trait.

use ctc_models::estm::{Estm, EstmParams};
use ctc_runtime::Model;
use nalgebra::SVector;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Allocations made by this thread. Only the measuring thread's own count is read: the test
    // harness's other threads may allocate at any time (they did on a loaded machine, which
    // made a process-wide counter flaky).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// This thread's allocation count so far.
fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: the thread-local may already be gone while a thread shuts down.
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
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

#[test]
fn evaluation_functions_do_not_allocate() {
    // Parameter values only need to be valid numbers here; take them from the shipped file.
    let pairs = ctc_test_support::model_params("estm");
    let p = EstmParams::from_pairs(&ctc_test_support::as_str_pairs(&pairs)).expect("params");
    let ps = p.to_array();
    let x = SVector::<f64, 8>::from([0.1, -0.05, 0.02, 0.1, 0.01, 0.2, -0.01, -0.3]);
    let u = SVector::<f64, 1>::new(0.05);
    let (xs, us) = (x.as_slice().to_vec(), u.as_slice().to_vec());
    let mut out8 = vec![0.0; 8];
    let mut out64 = vec![0.0; 64];
    let mut out1 = vec![0.0; Estm::NY];
    let model: &dyn Model = &Estm;
    // Preparing through the trait boxes the prepared model (once, before counting); the
    // inherent `Estm::prepare` and every evaluation through either do not allocate.
    let boxed = model.prepare(&ps);

    let before = allocations();
    let mut acc = 0.0;
    for _ in 0..100 {
        acc += Estm::mass_matrix(&p)[(0, 0)];
        acc += Estm::linear_matrix(&p)[(3, 3)];
        acc += Estm::nonlinear(&x, &u, &p)[5];
        acc += Estm::rhs(&x, &u, &p)[0];
        acc += Estm::jacobian(&x, &u, &p)[(1, 2)];
        acc += Estm::input_jacobian(&x, &u, &p)[(0, 0)];
        acc += Estm::outputs(&x, &u, &p)[0];
        model.rhs(&xs, &us, &ps, &mut out8);
        model.jacobian(&xs, &us, &ps, &mut out64);
        model.outputs(&xs, &us, &ps, &mut out1);
        model.mass_matrix(&ps, &mut out64);
        acc += out8[0] + out64[0] + out1[0];
        let prepared = Estm::prepare(&p);
        acc += prepared.rhs(&x, &u)[0];
        acc += prepared.jacobian(&x, &u)[(1, 2)];
        acc += prepared.input_jacobian(&x, &u)[(0, 0)];
        acc += prepared.outputs(&x, &u)[0];
        boxed.rhs(&xs, &us, &mut out8);
        boxed.jacobian(&xs, &us, &mut out64);
        boxed.input_jacobian(&xs, &us, &mut out8);
        boxed.outputs(&xs, &us, &mut out1);
        acc += out8[0] + out64[0] + out1[0];
    }
    let after = allocations();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "the evaluation functions allocated");
}
