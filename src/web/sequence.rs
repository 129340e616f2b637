//! Frame order for JavaScript: the natural sort of file names the core uses.

use crate::io::sequence::sort_frames;
use wasm_bindgen::prelude::*;

/// The order to take `names` (file names or relative paths) in as a sequence: indices into
/// `names`, naturally sorted by file name (`frame9` before `frame10`).
#[wasm_bindgen(js_name = naturalOrder)]
pub fn natural_order(names: Vec<String>) -> Vec<u32> {
    let mut items: Vec<(u32, &str)> = (0u32..).zip(names.iter().map(String::as_str)).collect();
    sort_frames(&mut items, |&(_, name)| name);
    items.into_iter().map(|(i, _)| i).collect()
}
