//! One-hidden-layer perceptron (being written).
