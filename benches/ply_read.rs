//! PLY read and write throughput on a scan-sized coloured mesh: 150k vertices (x y z, nx ny nz
//! as float, red green blue as uchar) and about 300k triangles (uchar count, int indices), in
//! every format. Run with `cargo bench --bench ply_read`.

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use bodyfuse::io::ply::{read_ply, write_ply_to_vec, Format, PlyMesh};
    use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
    use glam::Vec3;
    use std::hint::black_box;
    use std::time::Duration;

    /// A 375 x 400 grid wrapped on a body-sized cylinder with a wavy surface, in millimetres.
    fn scan_mesh() -> PlyMesh {
        let (rows, cols) = (400u32, 375u32);
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        let mut colors = Vec::new();
        for r in 0..rows {
            for c in 0..cols {
                let a = c as f32 / cols as f32 * std::f32::consts::TAU;
                let radius = 150.0 + 12.0 * (r as f32 * 0.05).sin() * (a * 3.0).cos();
                let normal = Vec3::new(a.cos(), 0.0, a.sin());
                positions.push(normal * radius + Vec3::Y * (r as f32 * 4.5));
                normals.push(normal);
                colors.push([(r % 256) as u8, (c % 256) as u8, 128, 255]);
            }
        }
        let mut triangles = Vec::new();
        for r in 0..rows - 1 {
            for c in 0..cols - 1 {
                let i = r * cols + c;
                triangles.push([i, i + 1, i + cols]);
                triangles.push([i + 1, i + cols + 1, i + cols]);
            }
        }
        PlyMesh {
            positions,
            normals: Some(normals),
            colors: Some(colors),
            triangles,
        }
    }

    fn bench(c: &mut Criterion) {
        let mesh = scan_mesh();
        let files: Vec<(Format, Vec<u8>)> = Format::ALL
            .iter()
            .map(|&f| {
                (
                    f,
                    write_ply_to_vec(&mesh, f, &["bench"]).expect("valid mesh"),
                )
            })
            .collect();

        let mut read = c.benchmark_group("ply_read");
        for (format, bytes) in &files {
            read.throughput(Throughput::Bytes(bytes.len() as u64));
            read.bench_with_input(
                BenchmarkId::from_parameter(format.name()),
                bytes,
                |b, bytes| b.iter(|| read_ply(black_box(bytes)).expect("readable")),
            );
        }
        read.finish();

        let mut write = c.benchmark_group("ply_write");
        for (format, bytes) in &files {
            write.throughput(Throughput::Bytes(bytes.len() as u64));
            write.bench_function(BenchmarkId::from_parameter(format.name()), |b| {
                let mut out = Vec::with_capacity(bytes.len());
                b.iter(|| {
                    out.clear();
                    bodyfuse::io::ply::write_ply(black_box(&mesh), *format, &["bench"], &mut out)
                        .expect("valid mesh");
                })
            });
        }
        write.finish();
    }

    criterion_group! {
        name = benches;
        config = Criterion::default()
            .sample_size(10)
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(3));
        targets = bench
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn main() {
    native::benches();
    criterion::Criterion::default()
        .configure_from_args()
        .final_summary();
}

#[cfg(target_arch = "wasm32")]
fn main() {}
