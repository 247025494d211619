//! Unit tests of the HMM core.

use super::*;

/// A 2-state, 3-symbol model with hand-checkable numbers.
fn model() -> Hmm {
    let emit = [0.5, 0.4, 0.1, 0.1, 0.3, 0.6];
    Hmm::new(
        &[0.6, 0.4],
        &[0.7, 0.3, 0.4, 0.6],
        Emission::Categorical {
            symbols: 3,
            log_probs: emit.iter().map(|p: &f64| p.ln()).collect(),
        },
    )
    .unwrap()
}

/// ln P(O) by summing over every state path.
fn brute_force(hmm: &Hmm, seq: &[usize]) -> f64 {
    let n = hmm.states();
    let mut total = 0.0;
    for code in 0..n.pow(seq.len() as u32) {
        let path: Vec<usize> = (0..seq.len())
            .map(|t| (code / n.pow(t as u32)) % n)
            .collect();
        let mut p = hmm.log_start[path[0]] + hmm.emission.log_prob(path[0], &[seq[0] as f64]);
        for t in 1..seq.len() {
            p += hmm.log_trans[path[t - 1] * n + path[t]]
                + hmm.emission.log_prob(path[t], &[seq[t] as f64]);
        }
        total += p.exp();
    }
    total.ln()
}

#[test]
fn forward_matches_brute_force_and_online_matches_forward() {
    let hmm = model();
    let seq = [0usize, 2, 1, 2, 0, 0];
    let flat: Vec<f64> = seq.iter().map(|&s| s as f64).collect();
    let ll = hmm.log_likelihood(&flat);
    assert!((ll - brute_force(&hmm, &seq)).abs() < 1e-12);
    let mut online = OnlineForward::new(&hmm);
    let mut last = 0.0;
    for (t, &s) in flat.iter().enumerate() {
        last = online.step(&hmm, &[s]);
        assert!((last - hmm.log_likelihood(&flat[..=t])).abs() < 1e-12);
    }
    assert_eq!(last, online.log_likelihood());
    for row in hmm.posteriors(&flat).chunks_exact(2) {
        assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn outlier_state_keeps_rows_stochastic_and_explains_far_frames() {
    let hmm = model().with_outlier_state(&[], &[], 1e-3).unwrap();
    assert_eq!(hmm.states(), 3);
    let close = hmm.log_likelihood(&[0.0, 0.0, 1.0]);
    assert!((close - model().log_likelihood(&[0.0, 0.0, 1.0])).abs() < 0.01);
    let gauss = Hmm::new(
        &[1.0],
        &[1.0],
        Emission::gaussian(2, vec![0.0, 0.0], vec![1.0, 1.0]),
    )
    .unwrap();
    let wide = gauss
        .with_outlier_state(&[0.0, 0.0], &[100.0, 100.0], 1e-3)
        .unwrap();
    let far = [40.0, -40.0];
    // Far from the trained state, the broad state explains the frame: by far less surprise.
    assert!(wide.log_likelihood(&far) > gauss.log_likelihood(&far) + 500.0);
    let near = [0.1, -0.2];
    assert!((wide.log_likelihood(&near) - gauss.log_likelihood(&near)).abs() < 0.01);
    assert!(matches!(
        gauss.with_outlier_state(&[0.0], &[1.0], 1e-3),
        Err(HmmError::Shape { .. })
    ));
}

#[test]
fn added_variance_widens_every_gaussian_state_and_nothing_else() {
    let mut gauss = Hmm::new(
        &[0.5, 0.5],
        &[0.9, 0.1, 0.2, 0.8],
        Emission::gaussian(2, vec![0.0, 1.0, 2.0, -1.0], vec![1.0, 0.5, 2.0, 0.25]),
    )
    .unwrap();
    gauss.add_variance(&[3.0, 0.0]).unwrap();
    let widened = Hmm::new(
        &[0.5, 0.5],
        &[0.9, 0.1, 0.2, 0.8],
        Emission::gaussian(2, vec![0.0, 1.0, 2.0, -1.0], vec![4.0, 0.5, 5.0, 0.25]),
    )
    .unwrap();
    let seq = [0.3, 0.9, 2.5, -1.2, -3.0, 4.0];
    assert_eq!(gauss.log_likelihood(&seq), widened.log_likelihood(&seq));
    // One state, x ~ N(0, 1): ln N(x; 0, 1 + 3) at x = 2.
    let mut one = Hmm::new(&[1.0], &[1.0], Emission::gaussian(1, vec![0.0], vec![1.0])).unwrap();
    one.add_variance(&[3.0]).unwrap();
    let expected = -0.5 * (std::f64::consts::TAU * 4.0).ln() - 0.5;
    assert!((one.log_likelihood(&[2.0]) - expected).abs() < 1e-12);
    assert!(matches!(
        one.add_variance(&[1.0, 1.0]),
        Err(HmmError::Shape { .. })
    ));
    assert!(matches!(
        one.add_variance(&[-1.0]),
        Err(HmmError::AddedVariance)
    ));
    assert!(matches!(
        one.add_variance(&[f64::NAN]),
        Err(HmmError::AddedVariance)
    ));
    // Discrete emissions have no variance: unchanged.
    let mut discrete = model();
    discrete.add_variance(&[1.0]).unwrap();
    assert_eq!(discrete, model());
}

#[test]
fn viterbi_finds_the_best_path() {
    let hmm = model();
    let seq = [0.0, 0.0, 2.0, 2.0, 2.0];
    let (path, score) = hmm.viterbi(&seq);
    assert_eq!(path, vec![0, 0, 1, 1, 1]);
    assert!(score <= hmm.log_likelihood(&seq));
}

#[test]
fn forbidden_transitions_and_unseen_symbols_never_give_nan() {
    let left_right = Hmm::new(
        &[1.0, 0.0],
        &[0.5, 0.5, 0.0, 1.0],
        Emission::Categorical {
            symbols: 2,
            log_probs: vec![0.0, f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0],
        },
    )
    .unwrap();
    for seq in [
        vec![0.0, 1.0, 1.0],
        vec![1.0, 0.0],
        vec![7.0, -1.0, 0.5, f64::NAN],
    ] {
        let ll = left_right.log_likelihood(&seq);
        assert!(!ll.is_nan(), "{seq:?}");
        let mut online = OnlineForward::new(&left_right);
        for s in &seq {
            assert!(!online.step(&left_right, &[*s]).is_nan());
        }
        assert!(left_right.posteriors(&seq).iter().all(|p| !p.is_nan()));
    }
    assert!(
        Hmm::new(
            &[0.5, 0.6],
            &[1.0, 0.0, 0.0, 1.0],
            Emission::Categorical {
                symbols: 1,
                log_probs: vec![0.0, 0.0]
            }
        )
        .is_err()
    );
    assert!(Hmm::new(&[1.0], &[1.0], Emission::gaussian(1, vec![0.0], vec![0.0])).is_err());
}

/// The forward step over every transition, forbidden ones included, as it was written before
/// it summed over the allowed ones only: `ln P(o_1 … o_t)` after each frame.
fn dense_online(hmm: &Hmm, seq: &[f64]) -> Vec<f64> {
    let n = hmm.states();
    let (mut alpha, mut total, mut out) = (vec![0.0; n], 0.0, Vec::new());
    for (t, o) in seq.iter().enumerate() {
        let next: Vec<f64> = (0..n)
            .map(|j| {
                let prior = if t == 0 {
                    hmm.log_start()[j]
                } else {
                    let terms: Vec<f64> = (0..n)
                        .map(|i| alpha[i] + hmm.log_trans()[i * n + j])
                        .collect();
                    log_sum_exp(&terms)
                };
                prior + hmm.emission.log_prob(j, &[*o])
            })
            .collect();
        let scale = log_sum_exp(&next);
        alpha = next.iter().map(|x| x - scale).collect();
        total += scale;
        out.push(total);
    }
    out
}

#[test]
fn online_forward_over_allowed_transitions_gives_the_dense_sums_to_the_bit() {
    let no = 0.0;
    // Left-right with a skip: half the transitions are forbidden.
    let trans = [
        0.6, 0.3, 0.1, no, //
        no, 0.7, 0.2, 0.1, //
        no, no, 0.8, 0.2, //
        no, no, no, 1.0,
    ];
    let emission = Emission::gaussian(1, vec![0.0, 1.0, 2.5, 4.0], vec![0.5, 0.3, 0.8, 0.4]);
    let hmm = Hmm::new(&[0.7, 0.2, 0.1, 0.0], &trans, emission).unwrap();
    let seq: Vec<f64> = (0..200)
        .map(|t| 2.0 + 2.2 * (t as f64 * 0.173).sin())
        .collect();
    let mut online = OnlineForward::new(&hmm);
    for (t, (o, dense)) in seq.iter().zip(dense_online(&hmm, &seq)).enumerate() {
        let ll = online.step(&hmm, &[*o]);
        assert_eq!(
            ll.to_bits(),
            dense.to_bits(),
            "frame {t}: {ll} against {dense}"
        );
    }
}
