//! A strict reader of numpy's `.npy` format (versions 1 to 3, little-endian numbers, C or
//! Fortran order): the declared shape must match the bytes present before anything is allocated.

/// Element values of an array: floats, or integers (any signed or unsigned width up to 64 bits).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum NpyData {
    Float(Vec<f64>),
    Int(Vec<i128>),
}

/// An n-dimensional array in C (row-major) order.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NpyArray {
    pub shape: Vec<usize>,
    pub data: NpyData,
    /// The numpy type string, e.g. `<f8`.
    pub descr: String,
}

/// Why an `.npy` payload could not be read.
pub(crate) type NpyError = String;

fn header_field<'a>(header: &'a str, key: &str) -> Result<&'a str, NpyError> {
    let pat = format!("'{key}':");
    let start = header
        .find(&pat)
        .ok_or_else(|| format!("header has no '{key}'"))?
        + pat.len();
    Ok(header[start..].trim_start())
}

fn parse_header(header: &str) -> Result<(String, bool, Vec<usize>), NpyError> {
    let descr = header_field(header, "descr")?;
    let descr = descr
        .strip_prefix('\'')
        .and_then(|d| d.split('\'').next())
        .ok_or("bad 'descr'")?
        .to_string();
    let fortran = header_field(header, "fortran_order")?;
    let fortran = if fortran.starts_with("True") {
        true
    } else if fortran.starts_with("False") {
        false
    } else {
        return Err("bad 'fortran_order'".into());
    };
    let shape = header_field(header, "shape")?;
    let inner = shape
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or("bad 'shape'")?;
    let shape = inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| format!("bad dimension '{s}'"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((descr, fortran, shape))
}

/// Reads one `.npy` payload.
pub(crate) fn read_npy(bytes: &[u8]) -> Result<NpyArray, NpyError> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err("not an .npy array".into());
    }
    let (len, start): (usize, usize) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(format!("unsupported .npy version {v}")),
    };
    let header = bytes
        .get(start..start.saturating_add(len))
        .ok_or("truncated .npy header")?;
    let header = std::str::from_utf8(header).map_err(|_| "non-text .npy header")?;
    let (descr, fortran, shape) = parse_header(header)?;
    let payload = &bytes[start + len..];
    let (kind, size) = match descr.as_str() {
        "<f8" => ('f', 8),
        "<f4" => ('f', 4),
        "<i8" => ('i', 8),
        "<i4" => ('i', 4),
        "<i2" => ('i', 2),
        "|i1" => ('i', 1),
        "<u8" => ('u', 8),
        "<u4" => ('u', 4),
        "<u2" => ('u', 2),
        "|u1" | "|b1" => ('u', 1),
        d => {
            return Err(format!(
                "unsupported dtype '{d}' (little-endian numbers only)"
            ))
        }
    };
    let count = shape
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or("shape overflows")?;
    if count.checked_mul(size) != Some(payload.len()) {
        return Err(format!(
            "shape {shape:?} of {descr} needs {} bytes, the array has {}",
            count.saturating_mul(size),
            payload.len()
        ));
    }
    let order = c_order_permutation(&shape, fortran);
    let at = |i: usize| &payload[i * size..(i + 1) * size];
    let data = match kind {
        'f' => NpyData::Float(
            order
                .map(|i| {
                    let b = at(i);
                    if size == 8 {
                        f64::from_le_bytes(b.try_into().expect("8 bytes"))
                    } else {
                        f32::from_le_bytes(b.try_into().expect("4 bytes")) as f64
                    }
                })
                .collect(),
        ),
        _ => NpyData::Int(
            order
                .map(|i| {
                    let b = at(i);
                    let mut buf = [0u8; 8];
                    buf[..size].copy_from_slice(b);
                    let u = u64::from_le_bytes(buf);
                    if kind == 'i' && size < 8 && (u >> (8 * size - 1)) & 1 == 1 {
                        (u as i128) - (1i128 << (8 * size))
                    } else if kind == 'i' {
                        u as i64 as i128
                    } else {
                        u as i128
                    }
                })
                .collect(),
        ),
    };
    Ok(NpyArray { shape, data, descr })
}

/// Indices into the stored elements, visited in C order.
fn c_order_permutation(shape: &[usize], fortran: bool) -> Box<dyn Iterator<Item = usize> + '_> {
    let count: usize = shape.iter().product();
    if !fortran || shape.len() < 2 {
        return Box::new(0..count);
    }
    // Fortran strides: the first index varies fastest.
    let mut strides = vec![1usize; shape.len()];
    for d in 1..shape.len() {
        strides[d] = strides[d - 1] * shape[d - 1];
    }
    Box::new((0..count).map(move |mut c| {
        let mut idx = 0;
        for d in (0..shape.len()).rev() {
            idx += (c % shape[d]) * strides[d];
            c /= shape[d];
        }
        idx
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(descr: &str, fortran: bool, shape: &str, payload: &[u8]) -> Vec<u8> {
        let mut h = format!(
            "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
            if fortran { "True" } else { "False" }
        );
        while (10 + h.len() + 1) % 64 != 0 {
            h.push(' ');
        }
        h.push('\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(h.len() as u16).to_le_bytes());
        out.extend_from_slice(h.as_bytes());
        out.extend_from_slice(payload);
        out
    }

    #[test]
    fn reads_c_and_fortran_order() {
        let vals: Vec<u8> = [1.0f64, 2.0, 3.0, 4.0, 5.0, 6.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let c = read_npy(&npy("<f8", false, "(2, 3)", &vals)).unwrap();
        assert_eq!(c.shape, vec![2, 3]);
        assert_eq!(c.data, NpyData::Float(vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]));
        let f = read_npy(&npy("<f8", true, "(2, 3)", &vals)).unwrap();
        assert_eq!(f.data, NpyData::Float(vec![1.0, 3.0, 5.0, 2.0, 4.0, 6.0]));
    }

    #[test]
    fn reads_signed_and_unsigned_ints() {
        let vals: Vec<u8> = [-1i32, 7].iter().flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(
            read_npy(&npy("<i4", false, "(2,)", &vals)).unwrap().data,
            NpyData::Int(vec![-1, 7])
        );
        assert_eq!(
            read_npy(&npy("<u4", false, "(2,)", &vals)).unwrap().data,
            NpyData::Int(vec![4294967295, 7])
        );
    }

    #[test]
    fn rejects_bad_headers_and_sizes() {
        let vals = [0u8; 16];
        assert!(read_npy(b"garbage").is_err());
        assert!(read_npy(&npy("<f8", false, "(3,)", &vals))
            .unwrap_err()
            .contains("needs 24 bytes"));
        assert!(read_npy(&npy(">f8", false, "(2,)", &vals))
            .unwrap_err()
            .contains("dtype"));
        assert!(read_npy(&npy(
            "<f8",
            false,
            "(99999999999, 99999999999, 99999999999)",
            &vals
        ))
        .is_err());
        let mut truncated = npy("<f8", false, "(2,)", &vals);
        truncated.truncate(20);
        assert!(read_npy(&truncated).is_err());
    }
}
