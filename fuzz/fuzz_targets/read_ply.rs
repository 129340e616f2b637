//! Fuzzes the PLY reader: any input either fails with an error that points inside it, or reads
//! as a consistent mesh that the writer writes and the reader reads back unchanged.
#![no_main]

use bodyfuse::io::ply::{read_ply, write_ply_to_vec, Format};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    match read_ply(data) {
        Err(e) => assert!(e.offset() <= data.len(), "{e}"),
        Ok(file) => {
            let mesh = &file.mesh;
            let n = mesh.positions.len();
            assert!(mesh.positions.iter().all(|p| p.is_finite()));
            assert!(mesh.triangles.iter().flatten().all(|&i| (i as usize) < n));
            for format in Format::ALL {
                let bytes = write_ply_to_vec(mesh, format, &[]).expect("a read mesh is writable");
                let again = read_ply(&bytes).expect("written files read back");
                assert_eq!(&again.mesh, mesh);
            }
        }
    }
});
