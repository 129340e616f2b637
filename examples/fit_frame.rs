//! Fits the body to one scan file (section 4.1's single-frame objective):
//!
//! `cargo run --release --example fit_frame -- SCAN.ply [-o BODY.ply] [--labels LABELS.bin]`
//!
//! The scan's units and up axis are detected from its extent. Without `--labels` every point
//! is cloth (the paper's all-cloth mode); a `synth` label file (`gt/<stem>.labels.bin`) gives
//! skin and cloth, and its floor and outlier points are left out. Prints the stages and the
//! final energies per term, and writes the posed detailed body as PLY in the scan's frame and
//! units (default: `<scan stem>.body.ply` next to the scan).

use bodyfuse::fit::{fit_single_frame, FitEvent, FitScan, PointLabel, SingleFrameOptions};
use bodyfuse::io::convention::Choice;
use bodyfuse::io::scan::{read_scan, sequence_convention};
use bodyfuse::model::default_model::default_model;
use bodyfuse::output::frame_mesh::mesh_ply;
use std::ops::ControlFlow;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (mut input, mut output, mut labels) = (None, None, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "-o" => output = args.next().map(PathBuf::from),
            "--labels" => labels = args.next().map(PathBuf::from),
            _ => input = Some(PathBuf::from(a)),
        }
    }
    let input = input.ok_or("usage: fit_frame SCAN.ply [-o BODY.ply] [--labels LABELS.bin]")?;
    let output = output.unwrap_or_else(|| input.with_extension("body.ply"));

    let scan = read_scan(&input)?;
    let convention =
        sequence_convention([&scan], Choice::Auto, Choice::Auto).ok_or("the scan has no points")?;
    eprintln!("{}: {}", scan.name, convention.describe());
    let positions = &scan.ply.mesh.positions;
    let label_codes = match &labels {
        Some(path) => {
            let (codes, _) = bodyfuse::synth::files::read_labels(&std::fs::read(path)?)?;
            if codes.len() != positions.len() {
                return Err(format!(
                    "{}: {} labels for {} points",
                    path.display(),
                    codes.len(),
                    positions.len()
                )
                .into());
            }
            Some(codes)
        }
        None => None,
    };
    let mut points = Vec::with_capacity(positions.len());
    let mut point_labels = Vec::with_capacity(positions.len());
    for (i, p) in positions.iter().enumerate() {
        let label = match label_codes.as_ref().map(|c| c[i]) {
            None | Some(1) => PointLabel::Cloth,
            Some(0) => PointLabel::Skin,
            Some(_) => continue, // floor, outlier
        };
        points.push(convention.to_internal(*p).as_dvec3());
        point_labels.push(label);
    }
    let fit_scan = FitScan::new(&points, Some(&point_labels))?;
    eprintln!("{} points, {} skin", fit_scan.len(), fit_scan.skin_count());

    let model = default_model();
    let mut progress = |e: &FitEvent| {
        if let FitEvent::StageFinished {
            stage,
            energies,
            iterations,
        } = e
        {
            eprintln!(
                "  {}: {iterations} iterations, energy {:.4e}",
                stage.name(),
                energies.total()
            );
        }
        ControlFlow::Continue(())
    };
    let clock = std::time::Instant::now();
    let fit = fit_single_frame(
        model,
        &fit_scan,
        &SingleFrameOptions::default(),
        &mut progress,
    )?;
    let e = &fit.energies;
    println!(
        "fitted in {:.2} s: skin {:.4e}, outside {:.4e}, fit {:.4e}, coupling {:.4e}, prior {:.4e}, floor {:.4e}, total {:.4e}; {:.2} % of the cloth inside",
        clock.elapsed().as_secs_f64(),
        e.skin,
        e.outside,
        e.fit,
        e.coupling,
        e.prior,
        e.floor,
        e.total(),
        100.0 * fit.inside_fraction
    );

    let comment = format!("bodyfuse single-frame fit of {}", scan.name);
    let ply = mesh_ply(
        &fit.posed,
        &model.data().triangles,
        &convention,
        &[&comment],
    )?;
    std::fs::write(&output, ply)?;
    println!("wrote {} ({})", output.display(), convention.units.name());
    Ok(())
}
