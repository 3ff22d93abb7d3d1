//! Integration tests of motionstyle-rbfnn: golden vectors, identities, ensembles, invariants.

mod candidates;
mod ensembles;
mod golden;
mod grid;
mod hostile;
mod network;
mod prediction;
mod props;
mod rols;
