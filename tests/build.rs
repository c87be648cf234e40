//! The main job (`cargo run --release`), the tests (`cargo test --workspace`)
//! and `pip install ./python` build the shared dependencies with the same
//! features (`crates/sailstab-workspace-hack`), so each compiles them once.

use std::collections::BTreeMap;
use std::process::Command;

/// Every package of the build `args` selects, with `edges` (`dev` for a
/// test build), with its features.
fn features(edges: &str, args: &[&str]) -> BTreeMap<String, String> {
    let out = Command::new(env!("CARGO"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["tree", "--offline", "-e", edges, "--prefix", "none"])
        .args(["-f", "{p}|{f}"])
        .args(args)
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| {
            let l = l.trim_end_matches(" (*)");
            let (p, f) = l.split_once('|')?;
            Some((p.split(" (").next()?.to_string(), f.to_string()))
        })
        .collect()
}

#[test]
fn feature_sets_agree() {
    let all = features("normal,build,dev", &["--workspace"]);
    for selection in [&["-p", "sailstab"][..], &["-p", "sailstab-py"]] {
        let own = features("normal,build", selection);
        for (package, f) in &own {
            assert_eq!(
                all.get(package),
                Some(f),
                "{selection:?}: {package} is built with [{f}], the workspace with [{}]; \
                 add the difference to crates/sailstab-workspace-hack",
                all.get(package).map_or("-", String::as_str)
            );
        }
    }
}
