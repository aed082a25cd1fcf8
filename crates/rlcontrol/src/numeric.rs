//! Small numeric helpers shared by every layer: the first argmax, max-norm distances.

/// Index of the first maximum of `values` (0 for an empty slice): ties go to the first.
///
/// ```
/// assert_eq!(rlcontrol::numeric::first_argmax(&[1.0, 3.0, 3.0]), 1);
/// ```
pub fn first_argmax(values: &[f64]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        if v > values[best] {
            best = i;
        }
    }
    best
}

/// The larger of `a` and `b`, and NaN when either is NaN: unlike `f64::max`, which drops a
/// NaN, so a residual or distance over values of which one became NaN is NaN, never a number
/// that looks converged.
///
/// ```
/// use rlcontrol::numeric::max_or_nan;
/// assert_eq!(max_or_nan(1.0, 2.0), 2.0);
/// assert!(max_or_nan(0.0, f64::NAN).is_nan() && f64::max(0.0, f64::NAN) == 0.0);
/// ```
pub fn max_or_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// The smaller of `a` and `b`, and NaN when either is NaN (see [`max_or_nan`]).
pub fn min_or_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

/// `max_i |a_i − b_i|`, the max-norm distance of two vectors of the same length (0 when empty;
/// NaN when a difference is NaN, infinite when one is).
///
/// ```
/// use rlcontrol::numeric::max_distance;
/// assert_eq!(max_distance(&[1.0, 2.0], &[1.5, -1.0]), 3.0);
/// assert!(max_distance(&[f64::INFINITY], &[f64::INFINITY]).is_nan());
/// ```
pub fn max_distance(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .fold(0.0, |m, (x, y)| max_or_nan(m, (x - y).abs()))
}

/// `max_i |a_i|` (0 when empty; NaN when an element is NaN).
pub fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, x| max_or_nan(m, x.abs()))
}

/// `max_i a_i` (`−∞` when empty).
pub fn max(a: &[f64]) -> f64 {
    a.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// A number as the lecture notes print it: `1`, `0.625`, `1.25`, at most six decimals, small
/// and huge magnitudes in scientific notation (`1.000e-9`).
///
/// ```
/// use rlcontrol::numeric::compact;
/// assert_eq!((compact(0.625), compact(2.0), compact(-0.0)), ("0.625".into(), "2".into(), "0".into()));
/// assert_eq!(compact(1e-9), "1.000e-9");
/// ```
pub fn compact(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return v.to_string();
    }
    if v.abs() < 1e-3 || v.abs() >= 1e9 {
        return format!("{v:.3e}");
    }
    let text = format!("{v:.6}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}
