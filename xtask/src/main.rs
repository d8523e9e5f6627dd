//! `cargo xtask fmu`: build the FMU binary (release), write `modelDescription/NAME.xml` (FMI
//! 2.0) and `modelDescription/fmi3/NAME.xml` (FMI 3.0) from the variable tables, and pack
//! `target/fmu/NAME.fmu` (FMI 2.0 Co-Simulation) and `target/fmu/fmi3/NAME.fmu` (FMI 3.0
//! Co-Simulation) of every model: one binary, which exports both standards' functions, in
//! both.
//!
//! `cargo xtask man`: write the man pages of `vbs` and `vbs-bridge` into `target/man/`.
//!
//! `cargo xtask start-values FILE.toml [MODEL]`: the start values that put the vehicle of a
//! params file into an FMU (VbsVehicle unless MODEL is given), as JSON on stdout
//! (`vbs_fmu::start`). Exit codes: 0 done, 1 the build, packing or params failed, 2 bad usage.

mod man;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use vbs_fmu::Kind;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("start-values") if args.len() == 2 || args.len() == 3 => {
            match start_values(&args[1], args.get(2).map_or("VbsVehicle", String::as_str)) {
                Ok(json) => {
                    print!("{json}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("xtask start-values: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Some("fmu") => match fmu() {
            Ok(files) => {
                for f in files {
                    println!("{}", f.display());
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("xtask fmu: {e}");
                ExitCode::from(1)
            }
        },
        Some("man") => {
            let dir = target_dir().join("man");
            match man::write_all(&dir) {
                Ok(files) => {
                    for f in files {
                        println!("{}", f.display());
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("xtask man: {e}");
                    ExitCode::from(1)
                }
            }
        }
        _ => {
            eprintln!(
                "usage: cargo xtask fmu   (builds target/fmu/NAME.fmu, FMI 2.0, and target/fmu/fmi3/NAME.fmu, FMI 3.0, of {})\n       cargo xtask start-values FILE.toml [MODEL]   (the start values that make MODEL, VbsVehicle by default, the vehicle of FILE.toml: JSON)\n       cargo xtask man   (writes the man pages of vbs and vbs-bridge into target/man/)",
                Kind::ALL.map(|k| k.info().name).join(", ")
            );
            ExitCode::from(2)
        }
    }
}

/// The start values of the vehicle of `file` for the FMU `model`, as JSON.
fn start_values(file: &str, model: &str) -> Result<String, String> {
    let Some(kind) = Kind::ALL.into_iter().find(|k| k.info().name == model) else {
        return Err(format!(
            "unknown model {model} (allowed: {})",
            Kind::ALL.map(|k| k.info().name).join(", ")
        ));
    };
    let path = Path::new(file);
    let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: {e}"))?;
    let p = vbs_model::params::Params::parse(&text, file).map_err(|e| e.to_string())?;
    vbs_fmu::start::start_values_json(kind, &p)
}

fn root() -> PathBuf {
    let xtask = Path::new(env!("CARGO_MANIFEST_DIR"));
    // The workspace: xtask's parent (`xtask/..` where it has none).
    xtask
        .parent()
        .map_or_else(|| xtask.join(".."), Path::to_path_buf)
}

/// The build's target directory (`CARGO_TARGET_DIR`, else `target/`).
fn target_dir() -> PathBuf {
    std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root().join("target"))
}

fn fmu() -> Result<Vec<PathBuf>, String> {
    let root = root();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "--package", "vbs-fmu", "--lib"])
        .current_dir(&root)
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of vbs-fmu failed ({status})"));
    }
    let target = target_dir();
    let so = target.join("release").join("libvbs_fmu.so");
    let binary = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
    let mut written = Vec::new();
    // (FMU and description directory under target/fmu and modelDescription/, the platform's
    // binary directory in the archive, the description).
    type Describe = fn(Kind) -> Result<String, String>;
    let versions: [(&str, &str, Describe); 2] = [
        ("", "linux64", Kind::model_description),
        ("fmi3", "x86_64-linux", Kind::model_description3),
    ];
    for (sub, platform, describe) in versions {
        let out_dir = target.join("fmu").join(sub);
        std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
        let md_dir = root.join("modelDescription").join(sub);
        std::fs::create_dir_all(&md_dir).map_err(|e| format!("{}: {e}", md_dir.display()))?;
        for kind in Kind::ALL {
            let info = kind.info();
            let md = describe(kind)?;
            let md_path = md_dir.join(format!("{}.xml", info.name));
            if std::fs::read_to_string(&md_path).ok().as_deref() != Some(md.as_str()) {
                std::fs::write(&md_path, &md).map_err(|e| format!("{}: {e}", md_path.display()))?;
                eprintln!("wrote {}", md_path.display());
            }
            let fmu_path = out_dir.join(format!("{}.fmu", info.name));
            let so = format!("binaries/{platform}/{}.so", info.name);
            pack(&fmu_path, info.name, &md, &so, &binary, info.description)?;
            written.push(fmu_path);
        }
    }
    Ok(written)
}

fn pack(
    path: &Path,
    name: &str,
    md: &str,
    so: &str,
    binary: &[u8],
    description: &str,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let file = std::fs::File::create(path).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let mut add = |entry: &str, data: &[u8]| -> Result<(), String> {
        zip.start_file(entry, opts).map_err(|e| err(&e))?;
        zip.write_all(data).map_err(|e| err(&e))
    };
    add("modelDescription.xml", md.as_bytes())?;
    add(so, binary)?;
    let doc = format!(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{name}</title></head><body><h1>{name}</h1><p>{}</p><p>See the project's README and docs/model.md for the equations; variables are described in modelDescription.xml.</p></body></html>\n",
        description.replace('<', "&lt;")
    );
    add("documentation/index.html", doc.as_bytes())?;
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}
