//! `cargo xtask man`: the man pages of `vbs` and `vbs-bridge`, one a command and one a
//! subcommand (`vbs.1`, `vbs-simulate.1`, `vbs-analyze-fill-limit.1`, …), rendered by
//! clap_mangen from the binaries' own clap definitions (`vbs_cli::cli`, `vbs_bridge::cli`), so
//! they say what `--help` says.

use clap::CommandFactory;
use std::path::{Path, PathBuf};

/// Write every page into `dir` (created if need be); the files written, in order.
pub fn write_all(dir: &Path) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = Vec::new();
    for cmd in [
        vbs_cli::cli::Cli::command(),
        vbs_bridge::cli::Cli::command(),
    ] {
        let mut cmd = cmd.disable_help_subcommand(true);
        // The crate's description says `vbs: …`; the page's NAME line names the command itself.
        let name = cmd.get_name().to_string();
        if let Some(about) = cmd.get_about().map(ToString::to_string)
            && let Some(rest) = about.strip_prefix(&format!("{name}: "))
        {
            cmd = cmd.about(rest.to_string());
        }
        // Built, each subcommand's display name is its path (`vbs-analyze-fill-limit`): its
        // page's name.
        cmd.build();
        write(cmd, dir, &mut written)?;
    }
    Ok(written)
}

fn write(cmd: clap::Command, dir: &Path, written: &mut Vec<PathBuf>) -> Result<(), String> {
    let man = clap_mangen::Man::new(cmd.clone()).manual("VBS reference software");
    let path = man
        .generate_to(dir)
        .map_err(|e| format!("{}: {e}", dir.join(man.get_filename()).display()))?;
    written.push(path);
    for sub in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        write(sub.clone(), dir, written)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

    use super::*;
    use std::process::Command;

    /// A page per command and subcommand, named as `man` looks them up, each giving its
    /// synopsis and options; rendered by `man -l` where man is installed.
    #[test]
    fn every_command_has_a_page_that_renders() {
        let dir = std::env::temp_dir().join(format!("vbs-xtask-man-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let written = write_all(&dir).unwrap();
        let names: Vec<String> = written
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        // cli/src/cli.rs and bridge/src/cli.rs: the commands and subcommands.
        for page in [
            "vbs.1",
            "vbs-analyze.1",
            "vbs-analyze-fill-limit.1",
            "vbs-analyze-size.1",
            "vbs-simulate.1",
            "vbs-figures.1",
            "vbs-params.1",
            "vbs-fit.1",
            "vbs-sweep.1",
            "vbs-completions.1",
            "vbs-bridge.1",
            "vbs-bridge-record.1",
            "vbs-bridge-sim-vehicle.1",
            "vbs-bridge-completions.1",
        ] {
            assert!(names.iter().any(|n| n == page), "{page} not in {names:?}");
        }
        assert!(!names.iter().any(|n| n.contains("help")), "{names:?}");
        // Each page is roff naming its command, and a command's flags are on its page.
        for (page, needles) in [
            (
                "vbs.1",
                &["simulate", "params", "completions", "vbs \\- the VBS model"][..],
            ),
            (
                "vbs-params.1",
                &["\\-\\-toml", "\\-\\-params", "\\-\\-set"][..],
            ),
            (
                "vbs-bridge-record.1",
                &["\\-\\-port", "\\-\\-out", "\\-\\-duration"][..],
            ),
        ] {
            let text = std::fs::read_to_string(dir.join(page)).unwrap();
            assert!(
                text.starts_with(".ie") || text.contains(".TH"),
                "{page}: {text}"
            );
            let stem = page.trim_end_matches(".1");
            assert!(text.contains(&format!(".TH {stem} 1")), "{page}");
            for n in needles {
                assert!(text.contains(n), "{page}: {n} in\n{text}");
            }
        }
        // Rendered as a user reads it.
        match Command::new("man").arg("--version").output() {
            Ok(o) if o.status.success() => {
                for page in &written {
                    let out = Command::new("man")
                        .arg("-l")
                        .arg(page)
                        .env("MANWIDTH", "100")
                        .env_remove("MAN_KEEP_FORMATTING")
                        .output()
                        .unwrap();
                    let text = String::from_utf8_lossy(&out.stdout);
                    assert!(out.status.success(), "man -l {}: {out:?}", page.display());
                    assert!(
                        text.contains("NAME") && text.contains("SYNOPSIS"),
                        "{}: {text}",
                        page.display()
                    );
                    let stderr = String::from_utf8_lossy(&out.stderr);
                    assert!(!stderr.contains("warning"), "{}: {stderr}", page.display());
                }
                let out = Command::new("man")
                    .arg("-l")
                    .arg(dir.join("vbs-params.1"))
                    .env("MANWIDTH", "100")
                    .output()
                    .unwrap();
                let text = String::from_utf8_lossy(&out.stdout);
                assert!(text.contains("--toml"), "{text}");
            }
            _ => eprintln!("man is not installed: the pages are not rendered (skipped)"),
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
