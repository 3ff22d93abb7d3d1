//! Integration tests of motionstyle-warp: golden vectors, slow references, properties.

mod align;
mod cow;
mod dtw;
mod golden;
mod naive;
mod props;
