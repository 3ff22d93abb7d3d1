//! Integration tests of motionstyle-rbfnn: golden vectors, identities, ensembles, invariants.

mod ensembles;
mod golden;
mod grid;
mod network;
mod prediction;
mod props;
mod rols;
