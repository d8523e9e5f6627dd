//! `vbs completions SHELL`: the completion scripts of bash, zsh and fish, generated from the
//! clap definitions, name every subcommand and their flags; where the shell is installed, it
//! reads the script without a syntax error.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use std::process::Command;

fn completions(shell: &str) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(["completions", shell])
        .output()
        .expect("vbs runs");
    assert!(
        out.status.success(),
        "vbs completions {shell}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The shell's syntax check (`bash -n`, `zsh -n`, `fish --no-execute`) of a script, where the
/// shell is installed.
fn syntax_ok(shell: &str, script: &str) {
    let dir = std::env::temp_dir().join(format!("vbs-completions-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("vbs.{shell}"));
    std::fs::write(&file, script).unwrap();
    let flag = if shell == "fish" {
        "--no-execute"
    } else {
        "-n"
    };
    match Command::new(shell).arg(flag).arg(&file).output() {
        Ok(o) => assert!(
            o.status.success(),
            "{shell} {flag}: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(_) => eprintln!("{shell} is not installed: its script's syntax is not checked"),
    }
    let _ = std::fs::remove_file(&file);
}

#[test]
fn completions_for_three_shells_name_the_subcommands_and_flags() {
    for shell in ["bash", "zsh", "fish"] {
        let script = completions(shell);
        // cli/src/cli.rs: the subcommands, the analyses, and flags of several commands.
        for word in [
            "analyze",
            "simulate",
            "figures",
            "params",
            "fit",
            "sweep",
            "completions",
            "fill-limit",
            "vent-time",
            "efficiency",
            "cabs",
            "size",
        ] {
            assert!(script.contains(word), "{shell}: no {word}");
        }
        // fish names long flags without their dashes (`-l toml`).
        let flag = |f: &str| match shell {
            "fish" => format!("-l {f}"),
            _ => format!("--{f}"),
        };
        for f in [
            "params",
            "set",
            "json",
            "toml",
            "plot",
            "scenario",
            "initial-depth",
            "free",
            "jobs",
        ] {
            assert!(script.contains(&flag(f)), "{shell}: no {}", flag(f));
        }
        // The shells themselves, as completion values of `vbs completions`.
        assert!(script.contains("zsh") && script.contains("fish"), "{shell}");
        syntax_ok(shell, &script);
    }
}

#[test]
fn an_unknown_shell_is_refused_naming_the_ones_allowed() {
    let out = Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(["completions", "tcsh"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("tcsh") && err.contains("bash") && err.contains("zsh"),
        "{err}"
    );
}
