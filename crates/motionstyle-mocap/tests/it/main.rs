//! The integration tests of motionstyle-mocap, one module per area.

mod cycles;
mod fk;
mod rotation;
