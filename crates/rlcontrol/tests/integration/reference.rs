//! The reference results of `rlcontrol::reference` that run in seconds in a debug build: every
//! exact check of chapters 1 and 3 (the cleaning-robot tables of Alg. 3.1 and 3.3, policy
//! search, optimistic planning, the MDPToolbox cross-check) passes, and so do the exact
//! checks of the near-optimal references of chapters 8 and 9. The statistical experiments of
//! chapters 4–9 take minutes and run with `rlcontrol reproduce`.

use rlcontrol::reference::distribution::replications;
use rlcontrol::reference::{
    Check, SECTIONS, Source, Summary, Verdict, approximation, online, select,
};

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
    assert_eq!(checks.len(), 29);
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
    assert_eq!(numbers, [1, 3, 4, 5, 6, 7, 8, 8, 9]);
    assert_eq!(select(None).unwrap().len(), 6);
    assert_eq!(select(Some("beyond")).unwrap()[0].numbers, &[] as &[u32]);
}

/// The notes' three MSEs are located in the toolbox's distribution over 300 draws of the
/// samples, each check citing its example and figure.
#[test]
fn rosenbrock_fits_are_distributions() {
    let checks = approximation::rosenbrock_checks(&mut |_| {}).unwrap();
    assert_eq!(checks.len(), 3);
    for (check, at) in checks.iter().zip([
        "Ex. 7.1, Fig. 7.3",
        "Ex. 7.1, Fig. 7.5",
        "Ex. 7.2, Fig. 7.6",
    ]) {
        assert!(!check.exact);
        assert_eq!(check.source, Source::notes(at));
        let d = check.distribution.as_ref().unwrap();
        assert_eq!(d.replications, replications(300));
        assert!(d.low < d.median && d.median < d.high, "{d:?}");
        assert!((0.0..=100.0).contains(&d.percentile));
        assert_eq!(check.pass, d.typical());
    }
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

/// Chapters 4–6: the MC distributions (two readings of the exploring starts) and the all-runs
/// statistic of the TD experiments are distributions over seeded replications with the
/// notes' value located in them, the replay of the Table 4.1 run is exact and passes, and the
/// section regenerates Table 4.1 and Fig. 5.1, 6.2 and 6.5 when asked.
#[test]
fn classical_rl_compares_distributions_and_regenerates_its_figures() {
    let section = select(Some("4")).unwrap()[0];
    let outcome = section.run_with_figures(&mut |_| {}).unwrap();
    let exact: Vec<&Check> = outcome.checks.iter().filter(|c| c.exact).collect();
    assert_all_exact_pass(
        &outcome
            .checks
            .iter()
            .filter(|c| c.exact)
            .cloned()
            .collect::<Vec<_>>(),
    );
    assert!(exact.iter().any(|c| c.name.starts_with("Table 4.1 run")));
    let mc: Vec<&Check> = outcome
        .checks
        .iter()
        .filter(|c| c.section.starts_with("§4") && !c.exact)
        .collect();
    assert_eq!(
        mc.len(),
        4,
        "two readings of the exploring starts, two figures each"
    );
    assert!(
        mc.iter()
            .all(|c| c.distribution.as_ref().unwrap().replications == replications(5000))
    );
    let td: Vec<&Check> = outcome
        .checks
        .iter()
        .filter(|c| c.section.starts_with("§5 Q-l") || c.section.starts_with("§6"))
        .filter(|c| !c.exact)
        .collect();
    // Ex. 5.1; Ex. 6.2 and its ratio; Ex. 6.4's two readings, each a ratio and a claim.
    assert_eq!(td.len(), 7, "{td:?}");
    for c in &td {
        assert!(matches!(c.source, Source::Notes { .. }), "{c:?}");
        if let Some(d) = &c.distribution {
            assert_eq!(d.replications, replications(1000), "{c:?}");
        }
    }
    assert_eq!(td.iter().filter(|c| c.distribution.is_some()).count(), 5);
    let ids: Vec<&str> = outcome.figures.iter().map(|f| f.id.as_str()).collect();
    for id in [
        "table-4-1-mc-policy-iteration",
        "mc-distribution",
        "fig-5-1-wrong-actions",
        "fig-6-2-wrong-actions",
        "fig-6-5-wrong-actions",
    ] {
        assert!(ids.contains(&id), "{id} missing from {ids:?}");
    }
    // Without figures the checks are the same.
    let checks = section.run(&mut |_| {}).unwrap();
    assert_eq!(checks, outcome.checks);
}
