//! `bodyfuse model info` and `bodyfuse model export`: inspect a body model and write instances.

use bodyfuse::model::default_model::{default_model, DEFAULT_MODEL_GLB};
use bodyfuse::model::presets::{preset_pose, PRESETS};
use bodyfuse::model::{load_model, BodyModel, Part, Pose};
use bodyfuse::output::body_export::{export_instance, BodyFormat};
use clap::{Args, Subcommand};
use glam::DVec3;
use sha2::{Digest, Sha256};
use std::borrow::Cow;

/// Body model commands.
#[derive(Subcommand)]
pub enum ModelCommand {
    /// Print a model's figures (vertices, joints, shape space, prior, version, checksum).
    Info {
        #[command(flatten)]
        model: ModelArg,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Write a model instance (shape + pose) as .glb, .ply or .obj.
    Export {
        #[command(flatten)]
        model: ModelArg,
        /// Shape coefficients, comma-separated (missing ones are zero).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        beta: Vec<f64>,
        /// A preset (rest, a-pose, t-pose, walk, crouch) or a JSON file
        /// `{"pose": [[x,y,z] per joint] or [3J numbers], "translation": [x,y,z]}` (axis-angle, radians).
        #[arg(long, default_value = "rest")]
        pose: String,
        /// Output file; the extension picks the format (.glb, .ply, .obj).
        #[arg(short, long)]
        output: String,
    },
}

/// The `--model FILE` option shared by the model commands.
#[derive(Args)]
pub struct ModelArg {
    /// A body model file (bodyfuse .glb or SMPL-layout .npz); the embedded default model if absent.
    #[arg(long)]
    model: Option<String>,
}

struct Loaded {
    model: Cow<'static, BodyModel>,
    source: String,
    sha256: String,
}

fn hex_sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn load(arg: &ModelArg) -> Result<Loaded, String> {
    match &arg.model {
        None => Ok(Loaded {
            model: Cow::Borrowed(default_model()),
            source: "embedded default model".into(),
            sha256: hex_sha256(DEFAULT_MODEL_GLB),
        }),
        Some(path) => {
            let bytes = std::fs::read(path).map_err(|e| format!("{path}: {e}"))?;
            let model = load_model(&bytes).map_err(|e| format!("{path}: {e}"))?;
            Ok(Loaded {
                model: Cow::Owned(model),
                source: path.clone(),
                sha256: hex_sha256(&bytes),
            })
        }
    }
}

fn info(arg: &ModelArg, as_json: bool) -> Result<(), String> {
    let loaded = load(arg)?;
    let m = &*loaded.model;
    let d = m.data();
    let explained = |k: usize| d.shape_variance_explained.get(k.checked_sub(1)?).copied();
    let influences = d.skin.influences() as f64 / m.n_vertices() as f64;
    let parts: Vec<(String, usize)> = Part::ALL
        .iter()
        .map(|p| {
            (
                p.name().to_string(),
                d.parts.iter().filter(|&&q| q == *p).count(),
            )
        })
        .filter(|(_, c)| *c > 0)
        .collect();
    let value = serde_json::json!({
        "source": loaded.source,
        "name": d.name,
        "version": d.version,
        "description": d.description,
        "sha256": loaded.sha256,
        "vertices": m.n_vertices(),
        "triangles": d.triangles.len(),
        "joints": m.n_joints(),
        "joint_names": d.skeleton.names(),
        "rest_pose": d.rest_pose,
        "shape_components": m.n_shape(),
        "shape_variance_explained": d.shape_variance_explained,
        "pose_correctives": m.has_pose_correctives(),
        "skin_influences_per_vertex": influences,
        "part_vertex_counts": parts.iter().map(|(n, c)| (n.clone(), serde_json::json!(c))).collect::<serde_json::Map<_, _>>(),
        "pose_prior": d.pose_prior.description(),
        "build": d.build_report.as_deref().and_then(|r| serde_json::from_str::<serde_json::Value>(r).ok()),
    });
    if as_json {
        println!("{}", serde_json::to_string_pretty(&value).expect("JSON"));
        return Ok(());
    }
    println!("model        {} {} ({})", d.name, d.version, loaded.source);
    println!("             {}", d.description);
    println!("sha256       {}", loaded.sha256);
    println!(
        "mesh         {} vertices, {} triangles",
        m.n_vertices(),
        d.triangles.len()
    );
    println!(
        "skeleton     {} joints, rest pose {}",
        m.n_joints(),
        d.rest_pose
    );
    println!("skinning     {influences:.2} influences per vertex");
    let pct = |k| explained(k).map_or("-".to_string(), |e| format!("{:.3} %", 100.0 * e));
    println!(
        "shape        {} components; variance explained: 10 -> {}, 16 -> {}, all -> {}",
        m.n_shape(),
        pct(10),
        pct(16),
        pct(m.n_shape())
    );
    println!(
        "correctives  {}",
        if m.has_pose_correctives() {
            "pose blend shapes B_p"
        } else {
            "none"
        }
    );
    let parts: Vec<String> = parts.iter().map(|(n, c)| format!("{n} {c}")).collect();
    println!("parts        {}", parts.join(", "));
    println!("pose prior   {}", d.pose_prior.description());
    if let Some(b) = value["build"].as_object() {
        for key in [
            "population",
            "samples",
            "variance_explained_32",
            "held_out_vertex_error_mean_mm",
            "held_out_vertex_error_max_mm",
            "held_out_joint_error_mean_mm",
            "held_out_joint_error_max_mm",
        ] {
            if let Some(v) = b.get(key) {
                println!("build        {key} = {v}");
            }
        }
    }
    Ok(())
}

fn parse_pose(model: &BodyModel, spec: &str) -> Result<Pose, String> {
    if let Some(p) = preset_pose(model, spec) {
        return Ok(p);
    }
    if !spec.ends_with(".json") {
        return Err(format!(
            "unknown pose '{spec}': use one of {} or a .json file",
            PRESETS.join(", ")
        ));
    }
    let text = std::fs::read_to_string(spec).map_err(|e| format!("{spec}: {e}"))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{spec}: {e}"))?;
    let numbers = |v: &serde_json::Value| -> Option<Vec<f64>> {
        let flat: Vec<&serde_json::Value> = match v.as_array()? {
            a if a.iter().all(|x| x.is_array()) => a
                .iter()
                .flat_map(|x| x.as_array().into_iter().flatten())
                .collect(),
            a => a.iter().collect(),
        };
        flat.iter().map(|x| x.as_f64()).collect()
    };
    let theta =
        numbers(&v["pose"]).ok_or_else(|| format!("{spec}: 'pose' must be an array of numbers"))?;
    if theta.len() != model.n_pose() {
        return Err(format!(
            "{spec}: {} pose values for a {}-joint model ({} expected)",
            theta.len(),
            model.n_joints(),
            model.n_pose()
        ));
    }
    let t = match v.get("translation") {
        None => DVec3::ZERO,
        Some(t) => match numbers(t).as_deref() {
            Some([x, y, z]) => DVec3::new(*x, *y, *z),
            _ => return Err(format!("{spec}: 'translation' must be 3 numbers")),
        },
    };
    if !theta.iter().all(|x| x.is_finite()) || !t.is_finite() {
        return Err(format!("{spec}: non-finite values"));
    }
    Ok(Pose::from_flat(&theta, t))
}

fn export(arg: &ModelArg, beta: &[f64], pose: &str, output: &str) -> Result<(), String> {
    let format = BodyFormat::from_path(output)
        .ok_or_else(|| format!("{output}: the extension must be .glb, .ply or .obj"))?;
    let loaded = load(arg)?;
    let m = &*loaded.model;
    if beta.len() > m.n_shape() {
        return Err(format!(
            "{} shape coefficients for a {}-component model",
            beta.len(),
            m.n_shape()
        ));
    }
    if !beta.iter().all(|b| b.is_finite()) {
        return Err("shape coefficients must be finite".into());
    }
    let pose = parse_pose(m, pose)?;
    let bytes = export_instance(m, beta, &pose, format).map_err(|e| format!("{output}: {e}"))?;
    std::fs::write(output, &bytes).map_err(|e| format!("{output}: {e}"))?;
    eprintln!("wrote {output} ({} bytes)", bytes.len());
    Ok(())
}

/// Runs a model subcommand.
pub fn run(command: &ModelCommand) -> Result<(), String> {
    match command {
        ModelCommand::Info { model, json } => info(model, *json),
        ModelCommand::Export {
            model,
            beta,
            pose,
            output,
        } => export(model, beta, pose, output),
    }
}
