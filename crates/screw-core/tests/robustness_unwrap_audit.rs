//! The `unwrap()` / `expect(` audit of issue 9, as a test: in the library code of every crate and of the Python
//! binding crate (outside `#[cfg(test)]` modules and comments), each `.unwrap()` or `.expect(` must carry a
//! comment within the three lines above it that says why it cannot fail (containing "invariant" or "cannot
//! fail"). `screw-core/src/strategies.rs` is test-support code (proptest strategies behind the
//! `proptest-support` feature) and is exempt.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn every_unwrap_in_library_code_is_a_documented_invariant() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = Vec::new();
    for dir in [
        "crates/screw-core/src",
        "crates/isocomp/src",
        "crates/hybrid3rpr/src",
        "python/src",
    ] {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.len() > 10, "found only {files:?}");
    let mut undocumented = Vec::new();
    for f in &files {
        if f.ends_with("strategies.rs") {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        // Library code ends where the unit-test module starts.
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        let lines: Vec<&str> = code.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            if t.starts_with("//") {
                continue;
            }
            let code_part = t.split("//").next().unwrap_or("");
            if !(code_part.contains(".unwrap()") || code_part.contains(".expect(")) {
                continue;
            }
            let context = lines[i.saturating_sub(3)..=i].join("\n").to_lowercase();
            if !(context.contains("invariant") || context.contains("cannot fail")) {
                undocumented.push(format!("{}:{}: {}", f.display(), i + 1, t));
            }
        }
    }
    assert!(
        undocumented.is_empty(),
        "unwrap/expect without an invariant comment:\n{}",
        undocumented.join("\n")
    );
}
