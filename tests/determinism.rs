//! The contract's determinism rule, in process: the thread count never changes a bit of the
//! state, and a run stopped, serialized, restored and continued equals the run that never
//! stopped, part by part. Cases from `runs/regression/` exercise every feature (squirmers in a
//! dense monolayer with collisions and a free wedge; 3-D squirmers with gravity, a fixed sphere
//! and far-field boundaries; fluid only).

mod common;

use common::{assert_same_state, load_case, run_and_hash, with_threads};
use squirm::log::PayloadHash;
use squirm::simulation::Simulation;
use squirm::simulation::serialize::{restore, state_parts};

const CASES: [&str; 3] = [
    "runs/regression/monolayer_wedge.toml",
    "runs/regression/free_3d_far_field.toml",
    "runs/regression/taylor_green_periodic.toml",
];

/// The default, implicit coupling (its Anderson iteration reduces over all points of all bodies,
/// and its fluid responses run the parallel solvers), at most three iterations a step to keep
/// the test short.
const IMPLICIT: [&str; 1] = ["forcing.max_iterations=3"];

/// The paper's explicit scheme, on the cases with bodies.
const EXPLICIT: [&str; 1] = ["forcing.coupling=\"explicit\""];

/// Every case in the default coupling, and the cases with bodies in the explicit one.
fn variants() -> Vec<(&'static str, Vec<&'static str>)> {
    let mut variants: Vec<(&str, Vec<&str>)> = CASES.iter().map(|case| (*case, IMPLICIT.to_vec())).collect();
    variants.extend(CASES[..2].iter().map(|case| (*case, EXPLICIT.to_vec())));
    variants
}

#[test]
fn one_and_two_threads_give_identical_states() {
    for (case, overrides) in variants() {
        let config = load_case(case, &[overrides.as_slice(), &["time.steps=8"]].concat());
        let run = |threads| {
            with_threads(threads, || {
                let mut simulation = Simulation::new(&config).unwrap();
                let mut payloads = PayloadHash::new();
                run_and_hash(&mut simulation, 8, &mut payloads);
                (simulation, payloads.finalize())
            })
        };
        let (one, one_payloads) = run(1);
        let (two, two_payloads) = run(2);
        assert_same_state(&one, &two);
        assert_eq!(one_payloads, two_payloads, "{case} {overrides:?}: logged payloads differ between 1 and 2 threads");
    }
}

#[test]
fn restored_run_continues_bitwise() {
    for (case, overrides) in variants() {
        let config = load_case(case, &overrides);
        let mut straight = Simulation::new(&config).unwrap();
        let mut ignored = PayloadHash::new();
        run_and_hash(&mut straight, 10, &mut ignored);

        let mut first_half = Simulation::new(&config).unwrap();
        run_and_hash(&mut first_half, 5, &mut ignored);
        let parts: Vec<(String, Vec<u8>)> =
            state_parts(&first_half.state).into_iter().map(|(n, b)| (n.to_string(), b)).collect();
        drop(first_half);
        let mut resumed = restore(&config, parts).expect("restore");
        run_and_hash(&mut resumed, 10, &mut ignored);
        assert_same_state(&straight, &resumed);
    }
}

#[test]
fn restore_refuses_a_state_of_another_configuration() {
    let config = load_case(CASES[0], &[]);
    let simulation = Simulation::new(&config).unwrap();
    let parts: Vec<(String, Vec<u8>)> =
        state_parts(&simulation.state).into_iter().map(|(n, b)| (n.to_string(), b)).collect();
    let other = load_case(CASES[0], &["domain.cells=[32,32,8]"]);
    let error = restore(&other, parts).err().expect("must refuse");
    assert!(error.contains("shape") || error.contains("bodies"), "{error}");
}

/// The implicit coupling's history (what its iteration learnt in the last steps) is part of the
/// state: saved after a step with iterations, absent before; a history whose vectors do not fit
/// the configuration's bodies is refused, not used.
#[test]
fn the_coupling_history_is_saved_and_checked_on_restore() {
    let config = load_case(CASES[0], &IMPLICIT);
    let mut simulation = Simulation::new(&config).unwrap();
    let names = |simulation: &Simulation| -> Vec<&str> {
        state_parts(&simulation.state).into_iter().map(|(name, _)| name).collect()
    };
    assert!(!names(&simulation).contains(&"coupling_history"), "no history before the first step");
    run_and_hash(&mut simulation, 2, &mut PayloadHash::new());
    assert!(simulation.coupling.iterations > 0, "the case must iterate");
    assert_eq!(names(&simulation).last(), Some(&"coupling_history"));

    let mut parts: Vec<(String, Vec<u8>)> =
        state_parts(&simulation.state).into_iter().map(|(n, b)| (n.to_string(), b)).collect();
    // The first difference's length, after the count: one unknown more than the bodies have.
    let history = &mut parts.last_mut().unwrap().1;
    let length = u64::from_le_bytes(history[8..16].try_into().unwrap());
    history[8..16].copy_from_slice(&(length + 1).to_le_bytes());
    let error = restore(&config, parts).err().expect("must refuse");
    assert!(error.contains("coupling_history") && error.contains("unknowns"), "{error}");
}
