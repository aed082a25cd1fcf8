//! Least-squares fitting of linear parametrizations.
