//! The figures of experiment results: learning curves with their 95% bands and the
//! controlled trajectory of an online experiment's first run.

use rlcontrol::eval::MeanInterval;
use rlcontrol::experiment::{ControlExperiment, ControlResult};
use rlcontrol::numeric::compact;
use rlcontrol_plot::{LineChart, Series, SeriesStyle, TimeSeries, angle_panels};

/// One learning curve (mean per trial) with its 95% band, labelled `label`.
pub fn curve_series(label: String, curve: &[MeanInterval]) -> Series {
    Series {
        label,
        x: (1..=curve.len()).map(|t| t as f64).collect(),
        mean: curve.iter().map(|m| m.mean).collect(),
        band: Some((
            curve.iter().map(|m| m.lower).collect(),
            curve.iter().map(|m| m.upper).collect(),
        )),
        style: SeriesStyle::Line,
    }
}

/// The reference return (of fuzzy Q-iteration's policy) as a dashed horizontal line over
/// the trials `x`, labelled with its value.
pub fn reference_series(reference: f64, x: Vec<f64>) -> Series {
    Series {
        label: format!(
            "reference return (fuzzy Q-iteration) {}",
            compact(reference)
        ),
        mean: vec![reference; x.len()],
        x,
        band: None,
        style: SeriesStyle::Dashed,
    }
}

/// A learning curve against the trial with its 95% band, and a horizontal reference line
/// (the fuzzy-Q-iteration return of an online experiment) when given.
pub fn curve_chart(
    title: String,
    y_label: &str,
    label: String,
    curve: &[MeanInterval],
    reference: Option<f64>,
) -> LineChart {
    let mut series = vec![curve_series(label, curve)];
    if let Some(reference) = reference {
        let x = series[0].x.clone();
        series.push(reference_series(reference, x));
    }
    LineChart {
        title,
        x_label: "trial".into(),
        y_label: y_label.into(),
        series,
        log_y: false,
    }
}

/// The learned policy's trajectory from the test state (run 0) as stacked panels: angle,
/// angular velocity, control and reward against time; `None` when the run recorded none or
/// the system has no preset sampling time.
pub fn trajectory(experiment: &ControlExperiment, result: &ControlResult) -> Option<TimeSeries> {
    let record = &result.runs.first()?.trajectory;
    let preset = rlcontrol::systems::build_system(&experiment.system)
        .ok()?
        .preset()?;
    let steps = record.steps();
    let d = record.dimension.max(1);
    let state = |k: usize| {
        (0..steps)
            .map(|t| record.states[t * d + k])
            .collect::<Vec<f64>>()
    };
    let panels: Vec<(String, Vec<f64>)> = (0..d)
        .map(|k| {
            let label = preset.state_labels.get(k).copied().unwrap_or("x");
            (label.to_string(), state(k))
        })
        .chain(record.action_series())
        .chain([("r".into(), record.rewards.clone())])
        .collect();
    Some(TimeSeries {
        title: format!(
            "{}: learned policy from the test state (run 0)",
            experiment.title()
        ),
        time: (0..steps)
            .map(|t| t as f64 * preset.sampling_time)
            .collect(),
        time_label: "t (s)".into(),
        angles: angle_panels(&panels),
        panels,
    })
}
