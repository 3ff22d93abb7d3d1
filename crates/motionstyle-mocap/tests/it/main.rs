//! The integration tests of motionstyle-mocap, one module per area.

mod analysis;
mod asf;
mod bvh;
mod cycles;
mod dataset;
mod fk;
mod gltf;
mod pose;
mod rotation;
mod synth;
