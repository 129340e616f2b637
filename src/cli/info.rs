//! `bodyfuse info`: what each PLY file holds (format, counts, attributes, bounds) and the units
//! and up axis detected for it and for the whole sequence.

use bodyfuse::io::convention::{Choice, Convention, Units, UpAxis};
use bodyfuse::io::ply::{Header, PropertyKind};
use bodyfuse::io::scan::{read_scan, sequence_convention, Scan};
use bodyfuse::io::sequence::collect_ply_files;
use clap::Args;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `bodyfuse info`.
#[derive(Args)]
pub struct InfoArgs {
    /// PLY files and/or folders of PLY files (a folder's frames are ordered by natural sort).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Length unit of the files: auto, mm, cm, dm or m.
    #[arg(long, default_value = "auto")]
    units: Choice<Units>,
    /// Up axis of the files: auto, y or z.
    #[arg(long, default_value = "auto")]
    up: Choice<UpAxis>,
    /// Print one JSON document on stdout instead of the table.
    #[arg(long)]
    json: bool,
}

/// Lists every file; a bad file is reported and the others still listed. Fails when any did.
pub fn run(args: InfoArgs) -> ExitCode {
    let files = match collect_ply_files(&args.inputs) {
        Ok(files) => files,
        Err(reason) => {
            eprintln!("bodyfuse info: {reason}");
            return ExitCode::FAILURE;
        }
    };
    if files.is_empty() {
        eprintln!("bodyfuse info: no PLY files in the given inputs");
        return ExitCode::FAILURE;
    }
    let results: Vec<_> = files.iter().map(|path| read_scan(path)).collect();
    let scans: Vec<&Scan> = results.iter().filter_map(|r| r.as_ref().ok()).collect();
    let sequence = sequence_convention(scans.iter().copied(), args.units, args.up);
    let failed = results.iter().filter(|r| r.is_err()).count();

    if args.json {
        let files: Vec<Value> = results
            .iter()
            .map(|r| match r {
                Ok(scan) => scan_json(scan, args.units, args.up),
                Err(e) => json!({ "file": e.name, "ok": false, "error": e.reason }),
            })
            .collect();
        let doc = json!({
            "files": files,
            "failed": failed,
            "sequence": sequence.map(|c| json!({ "frames": scans.len(), "convention": c })),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&doc).expect("JSON values serialise")
        );
    } else {
        for result in &results {
            match result {
                Ok(scan) => print_scan(scan, args.units, args.up),
                Err(e) => println!("{}\n  error       {}\n", e.name, e.reason),
            }
        }
        match sequence {
            Some(c) => println!(
                "sequence: {} of {} files read; {}",
                scans.len(),
                results.len(),
                c.describe()
            ),
            None => println!("sequence: no file could be read"),
        }
    }
    if failed > 0 {
        eprintln!("bodyfuse info: {failed} of {} files failed", results.len());
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

fn convention_of(scan: &Scan, units: Choice<Units>, up: Choice<UpAxis>) -> Option<Convention> {
    sequence_convention([scan], units, up)
}

/// Which of the attributes bodyfuse uses the file has.
fn attributes(scan: &Scan) -> Vec<&'static str> {
    let mesh = &scan.ply.mesh;
    let mut names = vec!["positions"];
    if mesh.normals.is_some() {
        names.push("normals");
    }
    if mesh.colors.is_some() {
        names.push("colours");
    }
    if !mesh.triangles.is_empty() {
        names.push("triangles");
    }
    names
}

fn property_list(header: &Header, element: usize) -> String {
    let props = &header.elements[element].properties;
    let names: Vec<String> = props
        .iter()
        .map(|p| match p.kind {
            PropertyKind::Scalar(t) => format!("{}:{}", p.name, t.name()),
            PropertyKind::List { count, item } => {
                format!("{}:list<{},{}>", p.name, count.name(), item.name())
            }
        })
        .collect();
    names.join(" ")
}

fn print_scan(scan: &Scan, units: Choice<Units>, up: Choice<UpAxis>) {
    let header = &scan.ply.header;
    let mesh = &scan.ply.mesh;
    println!("{}", scan.name);
    println!("  format      {}", header.format.name());
    for (i, e) in header.elements.iter().enumerate() {
        println!(
            "  element     {} {} ({})",
            e.name,
            e.count,
            property_list(header, i)
        );
    }
    let kind = if mesh.triangles.is_empty() {
        "point cloud"
    } else {
        "mesh"
    };
    println!(
        "  read        {} vertices, {} triangles ({kind})",
        mesh.positions.len(),
        mesh.triangles.len()
    );
    println!("  attributes  {}", attributes(scan).join(", "));
    if let Some(b) = scan.bounds() {
        println!(
            "  bounds      [{:.4}, {:.4}, {:.4}] .. [{:.4}, {:.4}, {:.4}]",
            b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z
        );
    }
    if let Some(c) = convention_of(scan, units, up) {
        println!("  convention  {}", c.describe());
    }
    for w in &scan.ply.warnings {
        println!("  warning     {w}");
    }
    for c in &header.comments {
        println!("  comment     {c}");
    }
    println!();
}

fn scan_json(scan: &Scan, units: Choice<Units>, up: Choice<UpAxis>) -> Value {
    let header = &scan.ply.header;
    let mesh = &scan.ply.mesh;
    let elements: Vec<Value> = header
        .elements
        .iter()
        .map(|e| {
            let props: Vec<Value> = e
                .properties
                .iter()
                .map(|p| match p.kind {
                    PropertyKind::Scalar(t) => json!({ "name": p.name, "type": t.name() }),
                    PropertyKind::List { count, item } => {
                        json!({ "name": p.name, "list": { "count": count.name(), "item": item.name() } })
                    }
                })
                .collect();
            json!({ "name": e.name, "count": e.count, "properties": props })
        })
        .collect();
    json!({
        "file": scan.name,
        "ok": true,
        "format": header.format.name(),
        "elements": elements,
        "vertices": mesh.positions.len(),
        "triangles": mesh.triangles.len(),
        "attributes": attributes(scan),
        "bounds": scan.bounds(),
        "convention": convention_of(scan, units, up),
        "warnings": scan.ply.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        "comments": header.comments,
        "obj_info": header.obj_info,
    })
}
