//! `rlcontrol run` on a sweep file: every cell of the `[sweep]` table in turn, each with its
//! seeded runs in parallel → `sweep.csv` (one row per cell, run and trial), `sweep.json` (the
//! final metrics of every cell with 95% intervals) and plots of the final metrics against the
//! swept values and of every cell's learning curve.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use rlcontrol::Termination;
use rlcontrol::eval::MeanInterval;
use rlcontrol::experiment::{ExperimentResult, PlotFormat, Sweep, SweepResult};
use rlcontrol_report::sweep::{sweep_files, sweep_summary, write_sweep_into};

use super::run::RunArgs;
use crate::format::{Table, number};
use crate::progress::Bar;
use crate::staging::Staging;

/// Runs (or with `--dry-run` lists) a sweep file into `directory`.
pub fn run(
    args: &RunArgs,
    path: &Path,
    mut sweep: Sweep,
    directory: PathBuf,
    plots: Vec<PlotFormat>,
) -> Result<ExitCode> {
    sweep
        .override_counts(args.runs, args.trials, args.seed)
        .with_context(|| path.display().to_string())?;
    let outputs = sweep_files(&sweep, &directory, &plots);
    if args.dry_run {
        let mut table = Table::new(vec!["cell".into(), "settings".into(), "runs".into()]);
        for cell in sweep.cells() {
            table.row(vec![
                cell.index.to_string(),
                cell.label(),
                cell.runs().to_string(),
            ]);
        }
        print!("{}", table.render());
        println!(
            "{} cells, {} trials",
            sweep.cells().len(),
            sweep.total_trials()
        );
        print!("{}", super::run::file_list("would write", &outputs));
        return Ok(ExitCode::SUCCESS);
    }
    if !args.overwrite {
        if let Some(existing) = outputs.iter().find(|f| f.exists()) {
            bail!(
                "{} exists; pass --overwrite to replace earlier results, or choose another --out",
                existing.display()
            );
        }
    }
    let mut bar = Bar::trials(sweep.total_trials() as u64, "trials")
        .with_hint("fewer values, runs or trials in the sweep file make it shorter");
    let start = Instant::now();
    let result = sweep
        .run(&mut bar)
        .with_context(|| path.display().to_string())?;
    bar.finish();
    let seconds = start.elapsed().as_secs_f64();
    let interrupted = result.termination == Termination::Stopped;
    // An interrupted sweep changes no earlier file; the files of a result are put in place
    // only when all of them are complete.
    let kept = interrupted && outputs.iter().any(|f| f.exists());
    let summary = if kept {
        sweep_summary(&result, &directory, seconds)
    } else {
        let staging = Staging::new(&directory)?;
        let summary =
            write_sweep_into(&sweep, &result, staging.path(), &directory, seconds, &plots)?;
        staging.commit()?;
        summary
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print!("{}", text_summary(&sweep, &result, seconds));
        if kept {
            println!(
                "wrote nothing: the earlier results in {} are kept",
                directory.display()
            );
        } else {
            println!(
                "wrote: sweep.csv, sweep.json and {} plots in {}",
                outputs.len() - 2,
                directory.display()
            );
        }
    }
    if interrupted {
        let done = format!(
            "interrupted after {} of {} cells",
            result.results.len(),
            sweep.cells().len()
        );
        if kept {
            eprintln!(
                "{done}: nothing written; the earlier results in {} are kept",
                directory.display()
            );
        } else {
            eprintln!("{done}: results so far written to {}", directory.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn interval_text(m: &Option<MeanInterval>) -> String {
    m.map_or("-".into(), |m| {
        format!(
            "{} [{}, {}]",
            number(m.mean),
            number(m.lower),
            number(m.upper)
        )
    })
}

fn text_summary(sweep: &Sweep, result: &SweepResult, seconds: f64) -> String {
    let mut text = format!(
        "{}: {} cells, {} trials in {seconds:.2} s{}\n",
        sweep.cells()[0].experiment.title(),
        result.results.len(),
        sweep.total_trials(),
        if result.termination == Termination::Stopped {
            " (stopped)"
        } else {
            ""
        }
    );
    let tabular = matches!(result.results.first(), Some(ExperimentResult::Tabular(_)));
    let mut header = vec!["cell".to_string()];
    header.extend(result.paths.iter().cloned());
    if tabular {
        header.extend(
            [
                "final ‖Q − Q*‖∞",
                "optimal at end",
                "all optimal by trial",
                "optimal from (mean)",
            ]
            .map(String::from),
        );
    } else {
        header.extend(
            [
                "final greedy return, 95% CI",
                "task met",
                "at end",
                "touched",
            ]
            .map(String::from),
        );
    }
    let mut table = Table::new(header);
    let finals = result.finals(if tabular { "q_error" } else { "greedy_return" });
    for ((cell, r), last) in result.cells.iter().zip(&result.results).zip(&finals) {
        let mut row = vec![cell.index.to_string()];
        row.extend(cell.values.iter().map(|(_, v)| match v {
            toml::Value::String(s) => s.clone(),
            other => other.to_string(),
        }));
        match r {
            ExperimentResult::Tabular(r) => {
                let o = &r.optimality;
                row.extend([
                    last.map_or("-".into(), |m| number(m.mean)),
                    format!("{} of {}", o.runs_optimal_at_end, r.runs.len()),
                    o.max_first_optimal.map_or("-".into(), |t| t.to_string()),
                    o.mean_optimal_from
                        .map_or("-".into(), |t| format!("{t:.1}")),
                ]);
            }
            ExperimentResult::Control(r) => {
                let runs = r.runs.len();
                let within = (r.fraction_within_at_end * runs as f64).round() as usize;
                row.extend([
                    interval_text(last),
                    format!("{} of {runs}", r.runs_meeting_task),
                    format!("{within} of {runs}"),
                    format!("{} of {runs}", r.runs_reaching),
                ])
            }
            _ => {}
        }
        table.row(row);
    }
    text.push_str(&table.render());
    if let Some(ExperimentResult::Control(first)) = result.results.first() {
        text.push_str(&format!("reference return {}\n", number(first.reference)));
        text.push_str(&crate::format::fit_width(&format!(
            "task met: runs whose final policy meets the task criterion, {}; at end: runs \
             within the margin of the reference after the last trial; touched (secondary): runs \
             whose greedy return touched that band in some trial\n",
            first.task,
        )));
    }
    text
}
