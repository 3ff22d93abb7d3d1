//! Experiments with the style models of `motionstyle-pipeline`: the evaluation of METHOD §7, the data-set
//! reports, the demo job and the HTML report page.
//!
//! This crate sits above the pipeline and adds nothing to what training, [`classify_style`] and
//! [`translate_style`] compute; it measures them:
//! - [`evaluation`]: cross-validated classification of style pairs and N-way sets beside KNN and SVM baselines
//!   (Table 3), learning curves, ablations, and translations measured against their controls, gathered in one
//!   [`evaluation::Report`] (JSON, Markdown);
//! - [`reports`]: reports on a data set without training a model, PCA explained variance (Fig. 7) and the
//!   RMSE of RBF models of style features (Table 2, Fig. 3);
//! - [`demo`]: the whole job on the synthetic walkers, from writing the data set to the translated walks;
//! - [`page`] and [`plot`]: the self-contained `report.html` with its SVG charts and stick-figure viewer;
//! - [`stream`]: a take fed frame by frame through the pipeline's `StyleStream`, as a live source would;
//! - [`translation`], [`training`], [`selection`] and the other job modules: what the commands of the `motionstyle`
//!   program do beyond parsing their arguments and printing.
//!
//! [`classify_style`]: motionstyle_pipeline::classify_style
//! [`translate_style`]: motionstyle_pipeline::translate_style
//!
//! ```
//! use motionstyle_experiments::plot::{Series, chart_svg, cumulative_percent};
//!
//! // The cumulative explained variance of three components, as the PCA report draws it.
//! let curve = cumulative_percent(&[0.5, 0.3, 0.2], 30);
//! assert_eq!(curve.last(), Some(&(3.0, 100.0)));
//! let svg = chart_svg("PCA", "components", "cumulative %", &[Series { label: "variance".into(), points: curve }], true)?;
//! assert!(svg.contains("<svg"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
#![doc(test(attr(deny(warnings))))]

pub mod convert;
pub mod csv;
pub mod demo;
mod error;
pub mod evaluation;
pub mod files;
pub mod inspect;
pub mod page;
pub mod plot;
pub mod reports;
pub mod retargeting;
pub mod selection;
pub mod stream;
pub mod training;
pub mod translation;
pub mod warping;

pub use error::{ExperimentsError, Result};
