//! The reference results of `rlcontrol::reference` that run in seconds in a debug build: every
//! exact check of chapters 1 and 3 (the cleaning-robot tables of Alg. 3.1 and 3.3, policy
//! search, optimistic planning, the MDPToolbox cross-check) passes, and so do the exact
//! checks of the near-optimal references of chapters 8 and 9. The statistical experiments of
//! chapters 4–9 take minutes and run with `rlcontrol reproduce`.

use rlcontrol::reference::{Check, SECTIONS, Summary, Verdict, approximation, online, select};

/// Asserts that every check is exact and passes, naming the ones that fail.
fn assert_all_exact_pass(checks: &[Check]) {
    let failing: Vec<String> = checks
        .iter()
        .filter(|c| c.verdict() != Verdict::Pass)
        .map(|c| {
            format!(
                "{} / {}: computed {}, literature {} ({})",
                c.section,
                c.name,
                c.computed,
                c.literature,
                c.verdict()
            )
        })
        .collect();
    assert!(failing.is_empty(), "{}", failing.join("\n"));
}

#[test]
fn exact_dynamic_programming_reproduces_every_reference() {
    let section = select(Some("§3")).unwrap();
    assert_eq!(section.len(), 1);
    let mut reported = Vec::new();
    let checks = section[0].run(&mut |c| reported.push(c.clone())).unwrap();
    assert_eq!(reported, checks, "every check is reported once, in order");
    assert_eq!(checks.len(), 27);
    assert_all_exact_pass(&checks);
    let summary = Summary::of(&checks);
    assert_eq!((summary.exact, summary.statistical), (checks.len(), 0));
    assert!(summary.all_exact_pass());
    let named = |name: &str| checks.iter().find(|c| c.name == name).unwrap();
    assert_eq!(
        named("Q5 = Q4 = Q*").computed,
        "0;0 1;0.625 0.5;1.25 0.625;2.5 1.25;5 0;0"
    );
    assert_eq!(named("evaluation sweeps").computed, "6, 5, 4, 5");
    assert!(
        checks
            .iter()
            .all(|c| c.section.starts_with('§') || c.section.contains("MDPToolbox"))
    );
}

#[test]
fn the_sections_cover_the_chapters_in_order() {
    let numbers: Vec<u32> = SECTIONS
        .iter()
        .flat_map(|s| s.numbers.iter().copied())
        .collect();
    assert_eq!(numbers, [1, 3, 4, 5, 6, 7, 8, 9]);
    assert_eq!(select(None).unwrap().len(), 4);
}

#[test]
fn rosenbrock_fits_are_statistical() {
    let checks = approximation::rosenbrock_checks(&mut |_| {}).unwrap();
    assert_eq!(checks.len(), 3);
    assert!(checks.iter().all(|c| !c.exact));
}

#[test]
fn the_dc_motor_reference_converges_and_settles() {
    let checks = approximation::fuzzy_reference_checks(&mut |_| {}).unwrap();
    assert_eq!(checks.len(), 2);
    assert_all_exact_pass(&checks);
}

#[test]
fn the_pendulum_references_agree() {
    let checks = online::pendulum_references(&mut |_| {}).unwrap();
    assert_eq!(checks.len(), 1);
    assert_all_exact_pass(&checks);
}
