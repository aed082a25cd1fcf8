//! Actor-critic (Alg. 9.3).
