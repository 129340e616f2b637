//! Frame sequences: which files make a sequence and in what order (natural sort of file names,
//! so BUFF's `<outfit_action>.<frame>.ply` and unpadded `frame9.ply`, `frame10.ply` both order).

use std::cmp::Ordering;

/// Compares two file names the way people read numbered frames: digit runs compare as numbers
/// (`frame9` < `frame10`), everything else character by character.
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    alphanumeric_sort::compare_str(a, b).then_with(|| a.cmp(b))
}

/// The file name part of a path written with `/` or `\` separators.
pub fn file_name(path: &str) -> &str {
    path.rsplit(['/', '\\']).next().unwrap_or(path)
}

/// The frame's stem: the file name without a `.ply` extension (any case), used to name outputs
/// (`frames/<stem>.body.ply`).
pub fn frame_stem(path: &str) -> &str {
    let name = file_name(path);
    match name.len().checked_sub(4) {
        Some(cut) if name.is_char_boundary(cut) && name[cut..].eq_ignore_ascii_case(".ply") => {
            &name[..cut]
        }
        _ => name,
    }
}

/// True when the name ends in `.ply` (any case).
pub fn is_ply_name(path: &str) -> bool {
    frame_stem(path).len() != file_name(path).len()
}

/// Orders sequence items by the natural order of their file names; items whose names tie are
/// ordered by their full path so the order never depends on how they arrived.
pub fn sort_frames<T>(items: &mut [T], path_of: impl Fn(&T) -> &str) {
    items.sort_by(|a, b| {
        let (pa, pb) = (path_of(a), path_of(b));
        natural_cmp(file_name(pa), file_name(pb)).then_with(|| natural_cmp(pa, pb))
    });
}

#[cfg(not(target_arch = "wasm32"))]
mod native {
    use super::{is_ply_name, sort_frames};
    use std::path::{Path, PathBuf};

    /// Expands command-line inputs into an ordered list of PLY files: a file is taken as given
    /// (whatever its extension), a folder contributes its `*.ply` files (not recursing). The
    /// result is naturally sorted by file name and free of duplicates.
    pub fn collect_ply_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
        let mut files = Vec::new();
        for input in inputs {
            if input.is_dir() {
                let entries = std::fs::read_dir(input)
                    .map_err(|e| format!("{}: cannot list folder: {e}", input.display()))?;
                for entry in entries {
                    let path = entry
                        .map_err(|e| format!("{}: cannot list folder: {e}", input.display()))?
                        .path();
                    if path.is_file() && is_ply_name(&path.to_string_lossy()) {
                        files.push(path);
                    }
                }
            } else if input.exists() {
                files.push(input.clone());
            } else {
                return Err(format!("{}: no such file or folder", input.display()));
            }
        }
        let mut keyed: Vec<(String, PathBuf)> = files
            .into_iter()
            .map(|p| (p.to_string_lossy().into_owned(), p))
            .collect();
        sort_frames(&mut keyed, |(name, _)| name);
        keyed.dedup_by(|a, b| same_file(&a.1, &b.1));
        Ok(keyed.into_iter().map(|(_, p)| p).collect())
    }

    fn same_file(a: &Path, b: &Path) -> bool {
        a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    }
}

#[cfg(not(target_arch = "wasm32"))]
pub use native::collect_ply_files;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_buff_names_and_unpadded_numbers() {
        let mut names = vec![
            "scans/t-shirt_hips.000010.ply",
            "scans/t-shirt_hips.000002.ply",
            "frame10.ply",
            "frame9.ply",
            "frame100.ply",
        ];
        sort_frames(&mut names, |n| n);
        assert_eq!(
            names,
            [
                "frame9.ply",
                "frame10.ply",
                "frame100.ply",
                "scans/t-shirt_hips.000002.ply",
                "scans/t-shirt_hips.000010.ply"
            ]
        );
    }

    #[test]
    fn order_does_not_depend_on_arrival() {
        let a = vec!["b/x1.ply", "a/x1.ply", "x2.ply"];
        let mut b = a.clone();
        b.reverse();
        let (mut a, mut b) = (a, b);
        sort_frames(&mut a, |n| n);
        sort_frames(&mut b, |n| n);
        assert_eq!(a, b);
    }

    #[test]
    fn stems_and_extensions() {
        assert_eq!(
            frame_stem("dir/soccer_hips.000123.ply"),
            "soccer_hips.000123"
        );
        assert_eq!(frame_stem("C:\\scans\\A.PLY"), "A");
        assert_eq!(frame_stem("noext"), "noext");
        assert_eq!(frame_stem("é.ply"), "é");
        assert!(is_ply_name("x.Ply"));
        assert!(!is_ply_name("x.obj"));
        assert!(!is_ply_name(".ply.txt"));
    }

    #[cfg(not(target_arch = "wasm32"))]
    #[test]
    fn collects_a_folder_in_natural_order() {
        let dir = tempfile::tempdir().unwrap();
        for name in ["f10.ply", "f9.ply", "notes.txt", "f1.PLY"] {
            std::fs::write(dir.path().join(name), b"").unwrap();
        }
        let extra = dir.path().join("f9.ply");
        let files = collect_ply_files(&[dir.path().to_path_buf(), extra]).unwrap();
        let names: Vec<_> = files
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["f1.PLY", "f9.ply", "f10.ply"]);
        assert!(collect_ply_files(&[dir.path().join("missing")])
            .unwrap_err()
            .contains("no such file"));
    }
}
