//! Axis ranges and tick labels: the data's bounds, padding (linear or logarithmic) and the
//! guards that keep plotters' tick placement finite.

use std::ops::Range;

use crate::error::{Result, invalid};

/// A short tick label: at most four decimals, exponent notation for very large or small values.
pub(crate) fn tick(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() {
        return if value.is_finite() {
            "0".into()
        } else {
            value.to_string()
        };
    }
    if !(1e-3..1e5).contains(&magnitude) {
        let text = format!("{value:.2e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let text = format!("{value:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// Running minimum and maximum.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bounds {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

impl Bounds {
    pub(crate) const EMPTY: Bounds = Bounds {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    pub(crate) fn add(&mut self, value: f64) {
        self.lo = self.lo.min(value);
        self.hi = self.hi.max(value);
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.lo > self.hi
    }
}

/// The largest ratio of the ends of a logarithmic axis; plotters' tick placement needs it finite.
const MAX_LOG_RATIO: f64 = 1e300;

/// `lo..hi`, or a range of its own around a (numerically) constant value, and whether it was
/// widened that way; an error when the span overflows.
pub(crate) fn tight_range(bounds: Bounds, what: &str) -> Result<(Range<f64>, bool)> {
    let Bounds { lo, hi } = bounds;
    let span = hi - lo;
    if !span.is_finite() {
        invalid!("the {what} values span too wide a range to plot ({lo:e} to {hi:e})");
    }
    let scale = lo.abs().max(hi.abs());
    if span <= scale * 1e-9 {
        let half = if scale == 0.0 { 1.0 } else { scale * 0.1 };
        return Ok((clamp_finite(lo - half)..clamp_finite(hi + half), true));
    }
    Ok((lo..hi, false))
}

fn clamp_finite(value: f64) -> f64 {
    value.clamp(-f64::MAX, f64::MAX)
}

/// `lo..hi` widened by 5 % on each side (see [`tight_range`] for constant values).
pub(crate) fn pad_linear(bounds: Bounds, what: &str) -> Result<Range<f64>> {
    let (range, widened) = tight_range(bounds, what)?;
    if widened {
        return Ok(range);
    }
    let margin = (range.end - range.start) * 0.05;
    let padded = clamp_finite(range.start - margin)..clamp_finite(range.end + margin);
    Ok(if (padded.end - padded.start).is_finite() {
        padded
    } else {
        range
    })
}

/// `lo..hi` (both positive) widened by 5 % of its decades on each side (a factor of 2 for a
/// constant value); an error when it spans more than [`MAX_LOG_RATIO`].
pub(crate) fn pad_log(bounds: Bounds) -> Result<Range<f64>> {
    let Bounds { lo, hi } = bounds;
    let ratio = hi / lo;
    if !ratio.is_finite() || ratio > MAX_LOG_RATIO {
        invalid!("the positive y values span too many decades to plot ({lo:e} to {hi:e})");
    }
    let factor = if ratio <= 1.0 + 1e-9 {
        2.0
    } else {
        ratio.powf(0.05)
    };
    let start = lo / factor;
    let end = (hi * factor).min(f64::MAX);
    let padded_ratio = end / start;
    Ok(
        if start > 0.0 && padded_ratio.is_finite() && padded_ratio <= MAX_LOG_RATIO * 1e4 {
            start..end
        } else {
            lo..hi
        },
    )
}
