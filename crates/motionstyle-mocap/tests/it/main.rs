//! The integration tests of motionstyle-mocap, one module per area.

mod fk;
mod rotation;
