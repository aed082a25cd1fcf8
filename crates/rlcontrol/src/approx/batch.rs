//! Evaluating a learned function on a batch of states: rows of `D` coordinates in, rows of
//! `width` values out, on rayon in fixed blocks of [`BATCH_CHUNK`] states (collected in order),
//! so the answer is bit for bit the same for any number of threads and the same as one state
//! at a time.

use rayon::prelude::*;

use super::QApproximator;
use crate::error::{Error, Result};
use crate::numeric::first_argmax;

/// States per parallel task of a batch evaluation. The blocks are fixed (not chosen by the
/// thread pool), and each state's values depend on that state only.
pub const BATCH_CHUNK: usize = 256;

/// Batches of fewer states are evaluated on the calling thread (the same values).
pub const PARALLEL_BATCH: usize = 2048;

/// The number of states in `states` (row-major, `dimension` coordinates each); a
/// [`Error::Shape`] when they are not whole rows.
pub fn batch_len(states: &[f64], dimension: usize) -> Result<usize> {
    if dimension == 0 || states.len() % dimension != 0 {
        return Err(Error::Shape(format!(
            "{} state coordinates are not whole states of dimension {dimension}",
            states.len()
        )));
    }
    Ok(states.len() / dimension)
}

/// `width` outputs for each state of `states` (`dimension` coordinates each), row-major:
/// `block(states, scratch, out)` fills the outputs of a block of states, with a scratch made
/// once per block. Blocks of [`BATCH_CHUNK`] states run on rayon for batches of at least
/// [`PARALLEL_BATCH`] states.
pub(crate) fn per_block<T, S, F>(
    states: &[f64],
    dimension: usize,
    width: usize,
    block: F,
) -> Result<Vec<T>>
where
    T: Clone + Default + Send,
    S: Default,
    F: Fn(&[f64], &mut S, &mut [T]) + Sync,
{
    let n = batch_len(states, dimension)?;
    let mut out = vec![T::default(); n * width];
    if width == 0 {
        return Ok(out);
    }
    let run = |x: &[f64], o: &mut [T]| block(x, &mut S::default(), o);
    if n >= PARALLEL_BATCH {
        out.par_chunks_mut(width * BATCH_CHUNK)
            .zip(states.par_chunks(dimension * BATCH_CHUNK))
            .for_each(|(o, x)| run(x, o));
    } else {
        for (o, x) in out
            .chunks_mut(width * BATCH_CHUNK)
            .zip(states.chunks(dimension * BATCH_CHUNK))
        {
            run(x, o);
        }
    }
    Ok(out)
}

/// `Q̂(x_i, u_j)` of `q` for every state of `states` (`dimension` coordinates each) and action,
/// row-major `n × M`: [`QApproximator::q_values_many`] on fixed blocks of states, in parallel
/// for large batches, bit for bit [`QApproximator::q_values`] state by state.
///
/// ```
/// use rlcontrol::approx::{LinearQ, QApproximator, basis::TriangularGrid, q_values_batch};
/// let grid = TriangularGrid::uniform(&[0.0], &[1.0], &[2])?;
/// let q = LinearQ { features: grid, actions: 2, theta: vec![0.0, 1.0, 2.0, 3.0] };
/// assert_eq!(q_values_batch(&q, 1, &[0.0, 0.5])?, [0.0, 2.0, 0.5, 2.5]);
/// assert!(q_values_batch(&q, 2, &[0.0, 0.5, 1.0]).is_err());
/// # Ok::<(), rlcontrol::Error>(())
/// ```
pub fn q_values_batch<Q: QApproximator>(
    q: &Q,
    dimension: usize,
    states: &[f64],
) -> Result<Vec<f64>> {
    per_block(
        states,
        dimension,
        q.num_actions(),
        |x, scratch: &mut Q::Scratch, out| q.q_values_many(x, scratch, out),
    )
}

/// The greedy action `argmax_j Q̂(x_i, u_j)` (ties to the first action) of every state, as
/// [`q_values_batch`] computes the values.
pub fn greedy_batch<Q: QApproximator>(
    q: &Q,
    dimension: usize,
    states: &[f64],
) -> Result<Vec<usize>> {
    let m = q.num_actions();
    per_block(
        states,
        dimension,
        1,
        |x, scratch: &mut (Q::Scratch, Vec<f64>), out: &mut [usize]| {
            let (scratch, values) = scratch;
            values.resize(out.len() * m, 0.0);
            q.q_values_many(x, scratch, values);
            for (slot, row) in out.iter_mut().zip(values.chunks(m.max(1))) {
                *slot = first_argmax(row);
            }
        },
    )
}
