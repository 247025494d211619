//! Baum-Welch recovers the parameters of the HMM that generated the data (seeded synthetic
//! sequences), up to a relabelling of the states, within the tolerances stated below.

use motif::model::hmm::train::BaumWelch;
use motif::model::hmm::{Emission, Hmm};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Generates `count` sequences of `frames` frames from `truth`.
fn sample(truth: &Hmm, count: usize, frames: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| truth.sample(frames, &mut rng).1)
        .collect()
}

/// For each true state, the fitted state it became (by `key`, nearest).
fn relabel(n: usize, key: impl Fn(usize, usize) -> f64) -> Vec<usize> {
    (0..n)
        .map(|t| {
            (0..n)
                .min_by(|&a, &b| key(t, a).total_cmp(&key(t, b)))
                .unwrap()
        })
        .collect()
}

fn fit(model: &mut Hmm, data: &[Vec<f64>]) {
    let refs: Vec<&[f64]> = data.iter().map(|s| s.as_slice()).collect();
    let bw = BaumWelch {
        iterations: 200,
        tolerance: Some(1e-7),
        emission_pseudo_count: 0.0,
        ..Default::default()
    };
    bw.fit(model, &refs).unwrap();
}

#[test]
fn gaussian_parameters_are_recovered() {
    let truth = Hmm::new(
        &[0.5, 0.3, 0.2],
        &[0.90, 0.06, 0.04, 0.05, 0.90, 0.05, 0.08, 0.02, 0.90],
        Emission::gaussian(
            2,
            vec![0.0, 0.0, 5.0, 1.0, -3.0, 6.0],
            vec![0.5, 1.0, 0.8, 0.6, 1.0, 0.7],
        ),
    )
    .unwrap();
    let data = sample(&truth, 40, 300, 11);
    let mut model = Hmm::new(
        &[1.0 / 3.0; 3],
        &[0.8, 0.1, 0.1, 0.1, 0.8, 0.1, 0.1, 0.1, 0.8],
        Emission::gaussian(2, vec![1.5, -1.0, 3.5, 2.5, -1.5, 4.5], vec![4.0; 6]),
    )
    .unwrap();
    fit(&mut model, &data);
    let (
        Emission::Gaussian {
            means: tm,
            variances: tv,
            ..
        },
        Emission::Gaussian {
            means: fm,
            variances: fv,
            ..
        },
    ) = (&truth.emission, &model.emission)
    else {
        unreachable!()
    };
    let map = relabel(3, |t, f| {
        (tm[2 * t] - fm[2 * f]).powi(2) + (tm[2 * t + 1] - fm[2 * f + 1]).powi(2)
    });
    let (tt, ft) = (truth.trans_probs(), model.trans_probs());
    for t in 0..3 {
        let f = map[t];
        for d in 0..2 {
            // 12,000 frames: means within 0.1, variances within 15%.
            assert!((tm[2 * t + d] - fm[2 * f + d]).abs() < 0.1, "mean {t}/{d}");
            assert!(
                (tv[2 * t + d] - fv[2 * f + d]).abs() < 0.15 * tv[2 * t + d],
                "variance {t}/{d}"
            );
        }
        for u in 0..3 {
            // Transitions within 0.03; the start (40 first frames) within 0.2.
            assert!(
                (tt[3 * t + u] - ft[3 * f + map[u]]).abs() < 0.03,
                "transition {t}->{u}"
            );
        }
        assert!(
            (truth.start_probs()[t] - model.start_probs()[f]).abs() < 0.2,
            "start {t}"
        );
    }
}

#[test]
fn categorical_parameters_are_recovered() {
    let emit = [0.6, 0.3, 0.05, 0.05, 0.05, 0.05, 0.3, 0.6];
    let truth = Hmm::new(
        &[0.7, 0.3],
        &[0.85, 0.15, 0.2, 0.8],
        Emission::Categorical {
            symbols: 4,
            log_probs: emit.iter().map(|p: &f64| p.ln()).collect(),
        },
    )
    .unwrap();
    let data = sample(&truth, 30, 400, 5);
    let guess = [0.4, 0.3, 0.2, 0.1, 0.1, 0.2, 0.3, 0.4];
    let mut model = Hmm::new(
        &[0.5, 0.5],
        &[0.6, 0.4, 0.4, 0.6],
        Emission::Categorical {
            symbols: 4,
            log_probs: guess.iter().map(|p: &f64| p.ln()).collect(),
        },
    )
    .unwrap();
    fit(&mut model, &data);
    let Emission::Categorical { log_probs, .. } = &model.emission else {
        unreachable!()
    };
    let fitted: Vec<f64> = log_probs.iter().map(|l| l.exp()).collect();
    let map = relabel(2, |t, f| {
        (0..4)
            .map(|k| (emit[4 * t + k] - fitted[4 * f + k]).powi(2))
            .sum()
    });
    assert_ne!(map[0], map[1]);
    let (tt, ft) = (truth.trans_probs(), model.trans_probs());
    for t in 0..2 {
        for k in 0..4 {
            // 12,000 symbols: emission probabilities within 0.03.
            assert!(
                (emit[4 * t + k] - fitted[4 * map[t] + k]).abs() < 0.03,
                "emission {t}/{k}"
            );
        }
        for u in 0..2 {
            assert!(
                (tt[2 * t + u] - ft[2 * map[t] + map[u]]).abs() < 0.04,
                "transition {t}->{u}"
            );
        }
    }
}
