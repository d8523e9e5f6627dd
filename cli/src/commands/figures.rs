//! `vbs figures --out DIR`: every figure this model can make, each as PNG, SVG and CSV; a
//! figure that fails is reported and the others still written (then exit 1).

use crate::cli::FiguresArgs;
use crate::commands::load_params;
use crate::error::CliError;
use crate::out::outln;
use std::time::Instant;
use vbs_figures::plot;
use vbs_figures::thesis::{ALL, Ctx, vehicle};

/// Run it.
pub fn run(args: &FiguresArgs) -> Result<(), CliError> {
    let ctx = Ctx::new(load_params(&args.p)?);
    for n in &args.only {
        if !ALL.iter().any(|s| s.number == *n) {
            let known: Vec<String> = ALL.iter().map(|s| s.number.to_string()).collect();
            return Err(CliError::BadInput(format!(
                "--only {n}: no such figure (this model makes figures {})",
                known.join(", ")
            )));
        }
    }
    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::BadInput(format!(
            "--out {}: cannot create the directory: {e}",
            args.out.display()
        ))
    })?;
    let mut chosen: Vec<_> = ALL
        .iter()
        .filter(|s| args.only.is_empty() || args.only.contains(&s.number))
        .collect();
    if args.only.is_empty() && !vehicle::available(&ctx) {
        // Asked for everything with a parameter set that has no vehicle scenarios: skip 14.
        chosen.retain(|s| s.number != 14);
        if !args.quiet {
            eprintln!(
                "vbs: note: {} has no vehicle scenarios; Fig. 14 is skipped",
                ctx.params.source
            );
        }
    }
    let start = Instant::now();
    let mut failed: Vec<(u32, CliError)> = Vec::new();
    for (i, spec) in chosen.iter().enumerate() {
        let t0 = Instant::now();
        // A figure that cannot be made is said at once and the others are still written.
        let files = spec
            .make(&ctx)
            .map_err(CliError::from)
            .and_then(|fig| plot::render(&fig, &args.out).map_err(CliError::from));
        let files = match files {
            Ok(files) => files,
            Err(e) => {
                eprintln!("vbs: Fig. {}: {e}", spec.number);
                failed.push((spec.number, e));
                continue;
            }
        };
        if !args.quiet {
            eprintln!(
                "[{}/{}] Fig. {:>2} {:<30} {:>6.0} ms",
                i + 1,
                chosen.len(),
                spec.number,
                spec.name,
                t0.elapsed().as_secs_f64() * 1e3
            );
        }
        for f in files {
            outln!("{}", f.display())?;
        }
    }
    if !args.quiet {
        eprintln!(
            "{} figures in {} ({:.2} s)",
            chosen.len() - failed.len(),
            args.out.display(),
            start.elapsed().as_secs_f64()
        );
    }
    verdict(&failed, chosen.len())
}

/// Exit 1 when a figure failed, naming them and the first one's reason; 2 when every
/// failure is the input's (a figure these parameters cannot make).
fn verdict(failed: &[(u32, CliError)], chosen: usize) -> Result<(), CliError> {
    let Some((first, reason)) = failed.first() else {
        return Ok(());
    };
    let numbers: Vec<String> = failed.iter().map(|(n, _)| n.to_string()).collect();
    let message = format!(
        "{} of {chosen} figures failed (Fig. {}); the first, Fig. {first}: {reason}",
        failed.len(),
        numbers.join(", ")
    );
    if failed.iter().all(|(_, e)| e.exit_code() == 2) {
        Err(CliError::BadInput(message))
    } else {
        Err(CliError::Failed(message))
    }
}
