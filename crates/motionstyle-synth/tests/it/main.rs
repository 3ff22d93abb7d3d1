//! The integration tests of motionstyle-synth.

mod rigs;
mod walkers;
