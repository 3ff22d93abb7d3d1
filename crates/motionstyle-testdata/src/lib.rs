//! Where the tests find the shared data (`../shared/data`) and golden vectors (`../shared/golden`), and what they
//! do when those are absent.
//!
//! The capture data (Bandai-Namco, CMU) and the golden vectors are not in the repository: they sit in `shared/`
//! beside it, read only. A test that needs them asks this crate for the folder; on a machine without them it
//! prints why and returns early, so `cargo test` works in a bare checkout. In CI that early return would be a
//! silent pass, so one switch turns every such skip into a failure:
//!
//! - **`MOTIONSTYLE_REQUIRE_DATA=1`**: a missing data folder or golden vector panics, naming the missing path and
//!   the switch. CI sets it (`export MOTIONSTYLE_REQUIRE_DATA=1` in `.ci/run`), as `GLTF_VALIDATOR_DIR` makes the
//!   glTF validation and `MOTIONSTYLE_REQUIRE_CHROMIUM` the browser checks fail instead of skipping. Any other
//!   value, or none, skips.
//! - **`MOTIONSTYLE_SHARED_DIR=DIR`**: looks for the data under `DIR` instead of `../shared` (`DIR/data/...`,
//!   `DIR/golden/...`), for a checkout elsewhere or to check the switch against a folder that does not exist:
//!   `MOTIONSTYLE_SHARED_DIR=/nonexistent MOTIONSTYLE_REQUIRE_DATA=1 cargo test -p motionstyle-warp --test it`
//!   fails, without the switch it skips.
//!
//! A skip prints `skipping: <path> is absent (shared data)` to standard error (`cargo test -- --nocapture`
//! shows it).
//!
//! ```no_run
//! // In a test: return early (or fail, under the switch) when the Bandai walks are absent.
//! let Some(dir) = motionstyle_testdata::bandai() else { return };
//! let labels = dir.join("labels.csv");
//! # let _ = labels;
//! ```
//!
//! Only tests, benches and `#[cfg(test)]` code use this crate (as a dev-dependency); it has no dependencies.

use std::path::{Path, PathBuf};

pub mod counting;

/// The switch that makes absent shared data fail a test instead of skipping it (value `1`).
pub const REQUIRE_DATA: &str = "MOTIONSTYLE_REQUIRE_DATA";

/// Overrides the shared folder (default: `shared/` beside the repository).
pub const SHARED_DIR: &str = "MOTIONSTYLE_SHARED_DIR";

/// The `shared/` folder beside the repository, as this crate's manifest folder (`crates/motionstyle-testdata`,
/// the depth of every crate) places it.
const DEFAULT_ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

/// The shared folder: `MOTIONSTYLE_SHARED_DIR` when set and not empty, else `shared/` beside the repository.
pub fn shared_root() -> PathBuf {
    match std::env::var_os(SHARED_DIR) {
        Some(dir) if !dir.is_empty() => PathBuf::from(dir),
        _ => PathBuf::from(DEFAULT_ROOT),
    }
}

/// `rel` under the shared folder (for example `data/bandai-namco`), whether or not it exists.
pub fn shared_path(rel: &str) -> PathBuf {
    shared_root().join(rel)
}

/// Whether absent shared data must fail the test: `MOTIONSTYLE_REQUIRE_DATA` is `1`.
pub fn require_data() -> bool {
    std::env::var_os(REQUIRE_DATA).is_some_and(|v| v == "1")
}

/// The decision, without the environment: `Ok(Some(dir))` when `dir/marker` exists (`dir` itself when `marker`
/// is empty), else `Err` naming the missing path and the switch when `required`, else `Ok(None)`.
pub fn lookup(dir: &Path, marker: &str, required: bool) -> Result<Option<PathBuf>, String> {
    let probe = missing_path(dir, marker);
    if probe.exists() {
        Ok(Some(dir.to_owned()))
    } else if required {
        Err(format!(
            "{} is absent (shared data) and {REQUIRE_DATA}=1 requires it; provide the shared folder (or point \
             {SHARED_DIR} at it), or unset {REQUIRE_DATA} to skip",
            probe.display()
        ))
    } else {
        Ok(None)
    }
}

fn missing_path(dir: &Path, marker: &str) -> PathBuf {
    if marker.is_empty() {
        dir.to_owned()
    } else {
        dir.join(marker)
    }
}

/// The shared folder `rel` when `rel/marker` exists (`rel` itself when `marker` is empty). Otherwise panics under
/// `MOTIONSTYLE_REQUIRE_DATA=1`, naming the missing path, or prints `skipping: <path> is absent (shared data)`
/// to standard error and returns `None`.
#[track_caller]
pub fn shared(rel: &str, marker: &str) -> Option<PathBuf> {
    let dir = shared_path(rel);
    match lookup(&dir, marker, require_data()) {
        Ok(Some(found)) => Some(found),
        Ok(None) => {
            eprintln!(
                "skipping: {} is absent (shared data)",
                missing_path(&dir, marker).display()
            );
            None
        }
        Err(message) => panic!("{message}"),
    }
}

/// The Bandai-Namco motion data (`data/bandai-namco`, with its `labels.csv`).
#[track_caller]
pub fn bandai() -> Option<PathBuf> {
    shared("data/bandai-namco", "labels.csv")
}

/// The CMU ASF/AMC excerpt (`data/cmu-asf-amc`, with its `12.asf`).
#[track_caller]
pub fn cmu() -> Option<PathBuf> {
    shared("data/cmu-asf-amc", "12.asf")
}

/// The golden vectors' `sub` (a folder such as `cow`, or a file such as `newrb/sine_1d.json`) under `golden/`,
/// when it exists.
#[track_caller]
pub fn golden(sub: &str) -> Option<PathBuf> {
    shared("golden", sub).map(|dir| dir.join(sub))
}

/// The headless browser on PATH (Debian's `chromium`, or `chromium-browser`, `google-chrome`), or `None` after
/// saying on stderr that the check named `what` skips; with `MOTIONSTYLE_REQUIRE_CHROMIUM` set, a missing browser
/// fails the test instead (CI installs it).
///
/// # Panics
/// When no browser is found and `MOTIONSTYLE_REQUIRE_CHROMIUM` is set.
#[track_caller]
pub fn chromium(what: &str) -> Option<&'static str> {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            std::process::Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    if found.is_none() {
        assert!(
            std::env::var_os("MOTIONSTYLE_REQUIRE_CHROMIUM").is_none(),
            "MOTIONSTYLE_REQUIRE_CHROMIUM is set but no chromium was found"
        );
        eprintln!("skipping {what}: no chromium on PATH (Debian package `chromium`)");
    }
    found
}

/// Runs the headless browser `chromium` on the local `page` with a fresh profile of its own (a new folder under
/// `profiles`, removed after), the flags every page test needs (no sandbox, no network services, no first-run
/// work) and the caller's `extra` (GPU or renderer flags, `--virtual-time-budget`, `--dump-dom`,
/// `--screenshot=...`).
///
/// Every call gets its own profile folder, so tests running at once in one process may pass the same
/// `profiles`: two browsers on one profile refuse to start (Chromium's profile lock).
///
/// # Panics
/// When the browser cannot be started.
pub fn headless_chromium(
    chromium: &str,
    page: &Path,
    profiles: &Path,
    extra: &[&str],
) -> std::process::Output {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let profile = profiles.join(format!("chromium-profile-{}-{call}", std::process::id()));
    let output = std::process::Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
        ])
        .args(extra)
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("run chromium");
    let _ = std::fs::remove_dir_all(&profile);
    output
}

/// The Khronos glTF-Validator's install folder and the mocap crate's driver script (`tests/gltf-validator`), or
/// `None` (printing why) when either is missing. With `GLTF_VALIDATOR_DIR` set (as CI does), a missing
/// validator or Node.js fails the test instead of skipping it, so a broken install cannot pass unnoticed.
pub fn gltf_validator() -> Option<(PathBuf, PathBuf)> {
    let required = std::env::var_os("GLTF_VALIDATOR_DIR");
    let dir = required
        .clone()
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("motionstyle-gltf-validator"));
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../motionstyle-mocap/tests/gltf-validator/validate.js");
    let problem = if !dir.join("node_modules/gltf-validator").is_dir() {
        Some(format!(
            "no gltf-validator under {} (install with `npm install --prefix DIR gltf-validator@2.0.0-dev.3.10` \
             and set GLTF_VALIDATOR_DIR=DIR)",
            dir.display()
        ))
    } else if std::process::Command::new("node")
        .arg("--version")
        .output()
        .is_err()
    {
        Some("`node` is not on PATH".to_owned())
    } else {
        None
    };
    match (problem, required) {
        (None, _) => Some((dir, script)),
        (Some(p), Some(_)) => panic!("GLTF_VALIDATOR_DIR is set but the validator cannot run: {p}"),
        (Some(p), None) => {
            eprintln!("skipping glTF validation: {p}");
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "motionstyle-testdata-{}-{name}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_present_marker_gives_the_folder_with_or_without_the_switch() {
        let dir = scratch("present");
        std::fs::write(dir.join("labels.csv"), "file\n").unwrap();
        for required in [false, true] {
            assert_eq!(lookup(&dir, "labels.csv", required), Ok(Some(dir.clone())));
            assert_eq!(lookup(&dir, "", required), Ok(Some(dir.clone())));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_absent_path_skips_without_the_switch() {
        let dir = scratch("absent");
        assert_eq!(lookup(&dir, "labels.csv", false), Ok(None));
        assert_eq!(lookup(&dir.join("nothing"), "", false), Ok(None));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_absent_path_fails_under_the_switch_naming_it_and_the_switch() {
        let dir = scratch("required");
        let err = lookup(&dir, "12.asf", true).unwrap_err();
        let missing = dir.join("12.asf").display().to_string();
        assert!(err.starts_with(&missing), "{err}");
        assert!(err.contains("MOTIONSTYLE_REQUIRE_DATA=1"), "{err}");
        assert!(err.contains("MOTIONSTYLE_SHARED_DIR"), "{err}");
        let err = lookup(&dir.join("nothing"), "", true).unwrap_err();
        assert!(
            err.starts_with(&dir.join("nothing").display().to_string()),
            "{err}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_default_root_is_shared_beside_the_repository() {
        // crates/motionstyle-testdata → the repository → its parent, where `shared/` lives.
        let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        assert!(repo.join("Cargo.toml").is_file());
        assert!(DEFAULT_ROOT.ends_with("/../../../shared"));
        if std::env::var_os(SHARED_DIR).is_none_or(|d| d.is_empty()) {
            assert_eq!(shared_root(), PathBuf::from(DEFAULT_ROOT));
            assert_eq!(
                shared_path("data/bandai-namco"),
                Path::new(DEFAULT_ROOT).join("data/bandai-namco")
            );
        }
    }

    #[test]
    fn shared_returns_none_for_an_absent_marker_without_the_switch() {
        if !require_data() {
            assert_eq!(shared("data", "no-such-marker-motionstyle-testdata"), None);
        }
    }
}
