//! An HMM's allowed transitions by column: for each state `j`, the states `i` it may be
//! entered from (`ln a_ij > -inf`) with `ln a_ij`, in order of `i`.
//!
//! A live forward step into `j` ([`OnlineForward`]) then reads one short slice instead of a
//! strided column of the row-major matrix, and skips the forbidden transitions. Their terms
//! are `-inf` (`α` is never NaN or `+inf`), which change neither the maximum nor the sum of a
//! [`log_sum_exp`] (it leaves `-inf` terms out of the sum), so the result is the same to the
//! bit. The default model's ergodic style models allow 371 of their 896 transitions.
//!
//! [`OnlineForward`]: crate::model::hmm::OnlineForward
//!
//! [`log_sum_exp`]: crate::model::logmath::log_sum_exp

/// See the module doc.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// `(i, ln a_ij)` for every allowed `i → j`, by `j`, then by `i`.
    into: Vec<(usize, f64)>,
    /// Where each column starts and ends in `into`.
    bounds: Vec<(usize, usize)>,
}

impl Columns {
    /// From the row-major `n × n` matrix of `ln a_ij` (`-inf` = forbidden).
    pub fn new(n: usize, log_trans: &[f64]) -> Columns {
        let (mut into, mut bounds) = (Vec::new(), Vec::with_capacity(n));
        for j in 0..n {
            let (start, column) = (into.len(), (0..n).map(|i| (i, log_trans[i * n + j])));
            into.extend(column.filter(|&(_, l)| l > f64::NEG_INFINITY));
            bounds.push((start, into.len()));
        }
        Columns { into, bounds }
    }

    /// Each state's allowed transitions into it, `(i, ln a_ij)`, in state order.
    pub fn iter(&self) -> impl Iterator<Item = &[(usize, f64)]> + '_ {
        self.bounds
            .iter()
            .map(|&(start, end)| &self.into[start..end])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_column_lists_the_allowed_transitions_into_its_state_in_order() {
        let no = f64::NEG_INFINITY;
        // 0 → {0, 1}, 1 → {1, 2}, 2 → {0, 2}.
        let log_trans = [-0.1, -2.0, no, no, -0.2, -1.5, -3.0, no, -0.05];
        let columns = Columns::new(3, &log_trans);
        let got: Vec<Vec<(usize, f64)>> = columns.iter().map(<[_]>::to_vec).collect();
        assert_eq!(
            got,
            vec![
                vec![(0, -0.1), (2, -3.0)],
                vec![(0, -2.0), (1, -0.2)],
                vec![(1, -1.5), (2, -0.05)],
            ]
        );
    }
}
