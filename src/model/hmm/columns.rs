//! An HMM's transitions by column, for the live steps: into each state `j`, every `ln a_ij` in
//! order of `i` (the decoder's best-predecessor search: one contiguous slice, forbidden
//! transitions included, no gaps or bounds checks), and the allowed ones alone with their `i`
//! (the forward sums of [`OnlineForward`]).
//!
//! A forward step over the allowed transitions skips terms that are `-inf` (`α` is never NaN or
//! `+inf`), which change neither the maximum nor the sum of a [`log_sum_exp`] (it leaves `-inf`
//! terms out of the sum), so its result is the same to the bit. The default model's ergodic
//! style models allow 371 of their 896 transitions. Built once with the model and shared by
//! every performer that runs it.
//!
//! [`OnlineForward`]: crate::model::hmm::OnlineForward
//! [`log_sum_exp`]: crate::model::logmath::log_sum_exp

/// See the module doc.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    states: usize,
    /// `[j * n + i]` is `ln a_ij`.
    dense: Vec<f64>,
    /// `(i, ln a_ij)` for every allowed `i → j`, by `j`, then by `i`.
    allowed: Vec<(usize, f64)>,
    /// Where each column starts and ends in `allowed`.
    bounds: Vec<(usize, usize)>,
}

impl Columns {
    /// From the row-major `n × n` matrix of `ln a_ij` (`-inf` = forbidden).
    pub fn new(n: usize, log_trans: &[f64]) -> Columns {
        let dense: Vec<f64> = (0..n * n).map(|k| log_trans[(k % n) * n + k / n]).collect();
        let (mut allowed, mut bounds) = (Vec::new(), Vec::with_capacity(n));
        for column in dense.chunks_exact(n.max(1)) {
            let start = allowed.len();
            let into = column.iter().copied().enumerate();
            allowed.extend(into.filter(|&(_, l)| l > f64::NEG_INFINITY));
            bounds.push((start, allowed.len()));
        }
        Columns {
            states: n,
            dense,
            allowed,
            bounds,
        }
    }

    /// Each state's column, `ln a_ij` for every `i`, in state order.
    pub fn dense(&self) -> std::slice::ChunksExact<'_, f64> {
        self.dense.chunks_exact(self.states.max(1))
    }

    /// Each state's allowed transitions into it, `(i, ln a_ij)`, in state order.
    pub fn allowed(&self) -> impl Iterator<Item = &[(usize, f64)]> + '_ {
        self.bounds
            .iter()
            .map(|&(start, end)| &self.allowed[start..end])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_column_holds_the_transitions_into_its_state_in_order() {
        let no = f64::NEG_INFINITY;
        // 0 → {0, 1}, 1 → {1, 2}, 2 → {0, 2}.
        let log_trans = [-0.1, -2.0, no, no, -0.2, -1.5, -3.0, no, -0.05];
        let columns = Columns::new(3, &log_trans);
        let allowed: Vec<Vec<(usize, f64)>> = columns.allowed().map(<[_]>::to_vec).collect();
        assert_eq!(
            allowed,
            vec![
                vec![(0, -0.1), (2, -3.0)],
                vec![(0, -2.0), (1, -0.2)],
                vec![(1, -1.5), (2, -0.05)],
            ]
        );
        let dense: Vec<&[f64]> = columns.dense().collect();
        assert_eq!(
            dense,
            vec![[-0.1, no, -3.0], [-2.0, -0.2, no], [no, -1.5, -0.05]]
        );
    }
}
