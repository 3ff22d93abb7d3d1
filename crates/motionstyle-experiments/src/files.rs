//! The one check that a file a job writes is not one of the files it reads.

use std::path::Path;

use crate::error::{ExperimentsError, Result};

/// Whether `a` and `b` name the same existing file: on unix the same device and inode, so that another spelling
/// of the path, a symbolic link or a hard link is caught; elsewhere the same canonical path. False when either
/// does not exist (an output that does not exist yet is never an input).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => (x.dev(), x.ino()) == (y.dev(), y.ino()),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Refuses to write `output` over one of `inputs`, each given with the name the user knows it by (a flag such as
/// `--target`, or `IN`).
///
/// # Errors
/// [`ExperimentsError::WouldOverwrite`] when `output` is the same file as an input: it names both, and the
/// input's name.
pub fn refuse_overwrite(output: &Path, inputs: &[(&str, &Path)]) -> Result<()> {
    match inputs.iter().find(|(_, input)| same_file(input, output)) {
        Some((name, input)) => Err(ExperimentsError::WouldOverwrite {
            output: output.display().to_string(),
            name: (*name).to_owned(),
            input: input.display().to_string(),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn another_spelling_a_link_and_a_hard_link_are_the_same_file() {
        let dir = std::env::temp_dir().join(format!("motionstyle-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let input = dir.join("in.csv");
        std::fs::write(&input, "1\n").unwrap();
        std::fs::hard_link(&input, dir.join("hard.csv")).unwrap();
        assert!(same_file(&input, &dir.join(".").join("in.csv")));
        assert!(same_file(&input, &dir.join("hard.csv")));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(&input, dir.join("soft.csv")).unwrap();
            assert!(same_file(&input, &dir.join("soft.csv")));
        }
        assert!(!same_file(&input, &dir.join("new.csv")));
        let e = refuse_overwrite(&dir.join("hard.csv"), &[("--target", &input)]).unwrap_err();
        assert!(
            e.to_string()
                .contains("hard.csv: refusing to write over the input file --target ("),
            "{e}"
        );
        match e {
            ExperimentsError::WouldOverwrite {
                output,
                name,
                input: i,
            } => assert_eq!(
                (output, name, i),
                (
                    dir.join("hard.csv").display().to_string(),
                    "--target".to_owned(),
                    input.display().to_string()
                )
            ),
            other => panic!("{other:?}"),
        }
        assert!(refuse_overwrite(&dir.join("new.csv"), &[("--target", &input)]).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
