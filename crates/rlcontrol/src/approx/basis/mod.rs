//! State basis functions: triangular (pyramidal) BFs on a grid, normalized Gaussian RBFs on a
//! grid, tile coding, polynomial and Fourier bases.
