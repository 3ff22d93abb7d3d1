//! (being written: see the crate description)
#![deny(missing_docs)]
#![doc(test(attr(deny(warnings))))]
