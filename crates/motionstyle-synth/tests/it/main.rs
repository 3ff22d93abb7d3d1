//! The integration tests of motionstyle-synth.

mod walkers;
