//! The minimum leaf size (at least `n_leaf` samples in every leaf, 1 unchanged) and batch
//! prediction (bit-identical to point-by-point prediction).

use super::forest::LEAF;
use super::*;
use crate::random::seeded;
use rand::RngExt;

/// `n` uniform points of `[−2, 2]²` and the Rosenbrock-like targets.
fn sample(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = seeded(seed);
    let states: Vec<f64> = (0..2 * n).map(|_| rng.random_range(-2.0..2.0)).collect();
    let targets = states
        .chunks(2)
        .map(|x| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2))
        .collect();
    (states, targets)
}

/// How many of `states` reach each node of `forest` that is a leaf, leaf by leaf.
fn leaf_counts(forest: &Forest, states: &[f64]) -> Vec<usize> {
    let mut counts = vec![0usize; forest.num_nodes()];
    for x in states.chunks(forest.dimension()) {
        for &root in forest.roots() {
            let mut index = root as usize;
            while forest.nodes()[index].attribute != LEAF {
                let node = forest.nodes()[index];
                index = if x[node.attribute as usize] <= node.value {
                    index + 1
                } else {
                    node.right as usize
                };
            }
            counts[index] += 1;
        }
    }
    forest
        .nodes()
        .iter()
        .zip(counts)
        .filter(|(node, _)| node.attribute == LEAF)
        .map(|(_, c)| c)
        .collect()
}

#[test]
fn a_leaf_size_of_one_is_the_default_rule() {
    let (states, targets) = sample(300, 1);
    let settings = ExtraTreesSettings {
        trees: 5,
        min_samples_split: 3,
        ..ExtraTreesSettings::default()
    };
    let default = Forest::grow(&settings, 2, &states, &targets).unwrap();
    let one = Forest::grow_with_leaf(&settings, 1, 2, &states, &targets).unwrap();
    assert_eq!(default, one);
}

#[test]
fn every_leaf_keeps_at_least_the_minimum() {
    let (states, targets) = sample(500, 2);
    for leaf in [1, 2, 5, 40] {
        let settings = ExtraTreesSettings {
            trees: 4,
            min_samples_split: 2,
            max_features: Some(1),
            seed: 9,
        };
        let forest = Forest::grow_with_leaf(&settings, leaf, 2, &states, &targets).unwrap();
        let counts = leaf_counts(&forest, &states);
        assert!(counts.iter().all(|&c| c >= leaf), "n_leaf = {leaf}");
        if leaf == 1 {
            assert!(counts.contains(&1));
        }
    }
    // Fewer than 2 n_leaf samples: a single leaf.
    let forest =
        Forest::grow_with_leaf(&ExtraTreesSettings::default(), 300, 2, &states, &targets).unwrap();
    assert_eq!(forest.num_nodes(), forest.num_trees());
    assert!(
        Forest::grow_with_leaf(&ExtraTreesSettings::default(), 0, 2, &states, &targets).is_err()
    );
}

/// The prediction one tree after the other, each walked alone.
fn reference(forest: &Forest, x: &[f64]) -> f64 {
    let (mut sum, mut low, mut high) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
    for &root in forest.roots() {
        let mut index = root as usize;
        while forest.nodes()[index].attribute != LEAF {
            let node = forest.nodes()[index];
            index = if x[node.attribute as usize] <= node.value {
                index + 1
            } else {
                node.right as usize
            };
        }
        let value = forest.nodes()[index].value;
        sum += value;
        low = low.min(value);
        high = high.max(value);
    }
    (sum / forest.num_trees() as f64).clamp(low, high)
}

#[test]
fn batch_prediction_is_bit_identical() {
    let (states, targets) = sample(700, 3);
    let settings = ExtraTreesSettings {
        trees: 19,
        ..ExtraTreesSettings::default()
    };
    let regressor = ExtraTreesRegressor::new(settings.clone(), 2)
        .unwrap()
        .with_min_samples_leaf(2)
        .unwrap();
    let mut regressor = regressor;
    regressor.fit(&states, &targets).unwrap();
    let (queries, _) = sample(601, 4);
    let mut out = vec![0.0; 601];
    regressor.predict_batch(&queries, &mut out);
    for (x, y) in queries.chunks(2).zip(&out) {
        assert_eq!(regressor.predict(x).to_bits(), y.to_bits());
        assert_eq!(reference(regressor.forest(), x).to_bits(), y.to_bits());
    }
    let actions: Vec<usize> = (0..700).map(|i| i % 3).collect();
    let inputs = StateActions {
        dimension: 2,
        states,
        actions,
    };
    let mut q = ExtraTrees::new(settings, 2, 4).unwrap();
    q.fit(&inputs, &targets).unwrap();
    let mut batch = vec![0.0; 601 * 4];
    q.q_values_batch(&queries, &mut batch);
    let mut one = [0.0; 4];
    for (x, row) in queries.chunks(2).zip(batch.chunks(4)) {
        q.q_values(x, &mut (), &mut one);
        assert_eq!(
            one.map(f64::to_bits),
            [0, 1, 2, 3].map(|j| row[j].to_bits())
        );
    }
    assert_eq!(&batch[3..4], &[0.0]); // no samples of action 3
    // The sequential blocks of q_values_many (chunks of 256, 256 and 89 states) give the same.
    let mut many = vec![1.0; 601 * 4];
    q.q_values_many(&queries, &mut (), &mut many);
    assert_eq!(
        many.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        batch.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}

#[test]
fn the_leaf_size_is_written_only_when_not_one() {
    let (states, targets) = sample(50, 5);
    let inputs = StateActions {
        dimension: 2,
        states,
        actions: vec![0; 50],
    };
    let mut q = ExtraTrees::new(ExtraTreesSettings::default(), 2, 1).unwrap();
    q.fit(&inputs, &targets).unwrap();
    assert!(
        !serde_json::to_string(&q)
            .unwrap()
            .contains("min_samples_leaf")
    );
    let mut q = q.with_min_samples_leaf(3).unwrap();
    q.fit(&inputs, &targets).unwrap();
    let text = serde_json::to_string(&q).unwrap();
    assert!(text.contains("\"min_samples_leaf\":3"));
    let read: ExtraTrees = serde_json::from_str(&text).unwrap();
    assert_eq!(read, q);
    assert!(serde_json::from_str::<ExtraTrees>(&text.replace(":3,", ":0,")).is_err());
}
