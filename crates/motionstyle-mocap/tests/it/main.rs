//! The integration tests of motionstyle-mocap, one module per area.

mod bvh;
mod cycles;
mod fk;
mod pose;
mod rotation;
mod dataset;
mod synth;
mod gltf;
mod asf;
