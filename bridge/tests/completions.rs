//! `vbs-bridge completions SHELL`: the scripts of bash, zsh and fish name the subcommands and
//! their flags (generated from the clap definitions).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use std::process::Command;

#[test]
fn completions_for_three_shells_name_the_subcommands_and_flags() {
    for shell in ["bash", "zsh", "fish"] {
        let out = Command::new(env!("CARGO_BIN_EXE_vbs-bridge"))
            .args(["completions", shell])
            .output()
            .unwrap();
        assert!(out.status.success(), "{shell}: {out:?}");
        let script = String::from_utf8(out.stdout).unwrap();
        for word in ["record", "sim-vehicle", "completions"] {
            assert!(script.contains(word), "{shell}: no {word}");
        }
        // bridge/src/cli.rs: flags of record and sim-vehicle (fish writes `-l NAME`).
        for f in ["port", "out", "script", "duration", "pty", "speed", "seed"] {
            let flag = if shell == "fish" {
                format!("-l {f}")
            } else {
                format!("--{f}")
            };
            assert!(script.contains(&flag), "{shell}: no {flag}");
        }
    }
    let bad = Command::new(env!("CARGO_BIN_EXE_vbs-bridge"))
        .args(["completions", "tcsh"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}
