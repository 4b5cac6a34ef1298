//! Shared helpers of the black-box tests: run the `accalib` binary, scratch directories, the
//! example data and a numeric JSON comparison.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The result of one run of the binary.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    /// Panic with the whole output unless the exit status is `code`.
    pub fn expect_code(&self, code: i32) -> &Run {
        assert_eq!(
            self.code, code,
            "exit status {} (expected {code})\nstdout:\n{}\nstderr:\n{}",
            self.code, self.stdout, self.stderr
        );
        assert!(
            !self.stderr.contains("panicked"),
            "the binary panicked:\n{}",
            self.stderr
        );
        self
    }

    /// Panic unless stderr contains `needle`.
    pub fn expect_stderr(&self, needle: &str) -> &Run {
        assert!(
            self.stderr.contains(needle),
            "stderr does not contain {needle:?}:\n{}",
            self.stderr
        );
        self
    }
}

/// Run `accalib` with the arguments, in `dir`.
pub fn accalib_in(dir: &Path, args: &[&str]) -> Run {
    let out: Output = Command::new(env!("CARGO_BIN_EXE_accalib"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the accalib binary runs");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Run `accalib` with the arguments, in the repository root.
pub fn accalib(args: &[&str]) -> Run {
    accalib_in(&repo_root(), args)
}

/// The repository root (two levels above this crate).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("the crate lives in crates/accalib-cli")
        .to_path_buf()
}

/// A fresh, empty scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("accalib-cli-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// A path inside the example data directory.
pub fn example(name: &str) -> PathBuf {
    repo_root().join("examples").join("data").join(name)
}

/// Path as &str (the tests only use UTF-8 paths).
pub fn s(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// The files in a directory, by name.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("readable directory")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Compare two JSON values: numbers to `tol` (absolute, or relative above 1), everything
/// else exactly; keys in `skip` are ignored at any depth. Returns the differences.
pub fn json_diff(
    a: &serde_json::Value,
    b: &serde_json::Value,
    tol: f64,
    skip: &[&str],
) -> Vec<String> {
    let mut out = Vec::new();
    diff_at("$", a, b, tol, skip, &mut out);
    out
}

fn diff_at(
    at: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
    tol: f64,
    skip: &[&str],
    out: &mut Vec<String>,
) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            let close = (x - y).abs() <= tol * x.abs().max(y.abs()).max(1.0);
            if !close {
                out.push(format!("{at}: {x:e} != {y:e}"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            for (k, v) in x {
                if skip.contains(&k.as_str()) {
                    continue;
                }
                match y.get(k) {
                    Some(w) => diff_at(&format!("{at}.{k}"), v, w, tol, skip, out),
                    None => out.push(format!("{at}.{k}: missing on the right")),
                }
            }
            for k in y.keys() {
                if !x.contains_key(k) && !skip.contains(&k.as_str()) {
                    out.push(format!("{at}.{k}: missing on the left"));
                }
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                out.push(format!("{at}: length {} != {}", x.len(), y.len()));
            } else {
                for (i, (v, w)) in x.iter().zip(y).enumerate() {
                    diff_at(&format!("{at}[{i}]"), v, w, tol, skip, out);
                }
            }
        }
        _ => {
            if a != b {
                out.push(format!("{at}: {a} != {b}"));
            }
        }
    }
}
