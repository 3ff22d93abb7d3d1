//! The counting allocator of `motionstyle-testdata`, installed for this test binary.

pub use motionstyle_testdata::counting::measure;

#[global_allocator]
static ALLOCATOR: motionstyle_testdata::counting::Counting =
    motionstyle_testdata::counting::Counting;
