//! `cargo xtask fmu`: build the FMU binary (release), write `modelDescription/NAME.xml` from
//! the variable tables, and pack `target/fmu/NAME.fmu` for VbsActuator, VbsHull and VbsVehicle.
//! `cargo xtask man`: write the man pages of `vbs` and `vbs-bridge` into `target/man/`.
//! Exit codes: 0 built, 1 the build or packing failed, 2 bad usage.

mod man;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use vbs_fmu::Kind;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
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
                "usage: cargo xtask fmu   (builds target/fmu/{{VbsActuator,VbsHull,VbsVehicle}}.fmu)\n       cargo xtask man   (writes the man pages into target/man/)"
            );
            ExitCode::from(2)
        }
    }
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
    let out_dir = target.join("fmu");
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let md_dir = root.join("modelDescription");
    std::fs::create_dir_all(&md_dir).map_err(|e| format!("{}: {e}", md_dir.display()))?;
    let mut written = Vec::new();
    for kind in Kind::ALL {
        let info = kind.info();
        let md = kind.model_description()?;
        let md_path = md_dir.join(format!("{}.xml", info.name));
        if std::fs::read_to_string(&md_path).ok().as_deref() != Some(md.as_str()) {
            std::fs::write(&md_path, &md).map_err(|e| format!("{}: {e}", md_path.display()))?;
            eprintln!("wrote {}", md_path.display());
        }
        let fmu_path = out_dir.join(format!("{}.fmu", info.name));
        pack(&fmu_path, info.name, &md, &binary, info.description)?;
        written.push(fmu_path);
    }
    Ok(written)
}

fn pack(path: &Path, name: &str, md: &str, binary: &[u8], description: &str) -> Result<(), String> {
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
    add(&format!("binaries/linux64/{name}.so"), binary)?;
    let doc = format!(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{name}</title></head><body><h1>{name}</h1><p>{}</p><p>See the project's README and docs/model.md for the equations; variables are described in modelDescription.xml.</p></body></html>\n",
        description.replace('<', "&lt;")
    );
    add("documentation/index.html", doc.as_bytes())?;
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}
