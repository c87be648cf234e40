//! Runs the binary and checks how it ended.

use std::process::{Command, Output};

/// The result of one run of `sailstab`.
pub struct Run {
    pub status: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `sailstab` with `args`.
pub fn sailstab(args: &[&str]) -> Run {
    let Output {
        status,
        stdout,
        stderr,
    } = Command::new(env!("CARGO_BIN_EXE_sailstab"))
        .args(args)
        .output()
        .expect("the sailstab binary runs");
    Run {
        status: status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&stdout).into_owned(),
        stderr: String::from_utf8_lossy(&stderr).into_owned(),
    }
}

/// Runs `sailstab` with `args` and the environment variables `env`.
pub fn sailstab_env(args: &[&str], env: &[(&str, &str)]) -> Run {
    let Output {
        status,
        stdout,
        stderr,
    } = Command::new(env!("CARGO_BIN_EXE_sailstab"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("the sailstab binary runs");
    Run {
        status: status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&stdout).into_owned(),
        stderr: String::from_utf8_lossy(&stderr).into_owned(),
    }
}

/// Runs `sailstab` with `args` and `input` on standard input.
pub fn sailstab_stdin(args: &[&str], input: &str) -> Run {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_sailstab"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the sailstab binary runs");
    if let Some(mut stdin) = child.stdin.take() {
        stdin
            .write_all(input.as_bytes())
            .expect("stdin accepts the input");
    }
    let Output {
        status,
        stdout,
        stderr,
    } = child.wait_with_output().expect("sailstab finishes");
    Run {
        status: status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&stdout).into_owned(),
        stderr: String::from_utf8_lossy(&stderr).into_owned(),
    }
}

impl Run {
    /// Asserts success and parses stdout as one JSON document.
    pub fn json(&self) -> serde_json::Value {
        assert_eq!(self.status, 0, "stderr: {}", self.stderr);
        serde_json::from_str(&self.stdout).expect("stdout is one JSON document")
    }

    /// Asserts a clean refusal: exit status `code`, exactly one line on
    /// stderr prefixed with the program name, nothing on stdout, no panic.
    pub fn assert_refused(&self, code: i32, args: &[&str]) {
        assert_eq!(
            self.status, code,
            "{args:?}: status {} stderr {}",
            self.status, self.stderr
        );
        assert!(
            !self.stderr.contains("panicked"),
            "{args:?} panicked: {}",
            self.stderr
        );
        assert_eq!(
            self.stderr.lines().count(),
            1,
            "{args:?}: stderr not one line: {}",
            self.stderr
        );
        assert!(
            self.stderr.starts_with("sailstab: "),
            "{args:?}: {}",
            self.stderr
        );
        assert!(
            self.stdout.is_empty(),
            "{args:?}: partial output {}",
            self.stdout
        );
    }
}

/// A fresh empty directory for one test: `sailstab-{kind}-{name}-{pid}`.
pub fn scratch_dir(kind: &str, name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("sailstab-{kind}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `dir/name` as a string argument.
pub fn file_in(dir: &std::path::Path, name: &str) -> String {
    dir.join(name).to_str().unwrap().to_string()
}

/// Runs `sailstab` with `args`, which must succeed.
pub fn run_ok(args: &[&str]) {
    let r = sailstab(args);
    assert_eq!(r.status, 0, "{args:?}: {}", r.stderr);
}
