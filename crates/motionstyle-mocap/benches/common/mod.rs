//! Inputs shared by the benches and the unit tests that compare the benchmarked paths: real takes from
//! `../shared/data`, read with the crate root's `Clip`, `asf` and `bvh` (the library's own modules in the unit
//! tests, the imported crate's in the benches).

use super::{Clip, asf, bvh};

/// A Bandai-Namco walk (`dataset-2_walk_normal_001`) and the CMU walk (`12.asf` + `02_01.amc`), or `None` when
/// either data set is absent.
pub fn bandai_and_cmu_walks() -> Option<(Clip, Clip)> {
    let (bandai, cmu) = (
        motionstyle_testdata::bandai()?,
        motionstyle_testdata::cmu()?,
    );
    let take = bvh::read_file(&bandai.join("dataset-2/dataset-2_walk_normal_001.bvh"))
        .expect("the Bandai take reads");
    let walk = asf::read_file(
        &cmu.join("12.asf"),
        &cmu.join("02_01.amc"),
        &asf::ImportOptions::default(),
    )
    .expect("the CMU walk reads");
    Some((take, walk))
}
