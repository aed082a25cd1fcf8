//! Nonparametric Q regressors: local linear regression over a k-d tree, and extremely
//! randomized trees.
