//! The two labels of section 4: a scan point (or alignment vertex) is skin (`S_skin`, fitted
//! tightly by Eq. 3) or cloth (`S_cloth`, kept outside by Eq. 4 and loosely fitted by E_fit).

/// Skin or cloth. Hair, shoes, the floor and stray points are cloth: only skin is fitted tightly.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Label {
    /// Visible skin.
    Skin = 0,
    /// Everything else (garments, hair, shoes, floor, outliers); the safe default.
    #[default]
    Cloth = 1,
}

impl Label {
    /// Whether this is [`Label::Skin`].
    pub fn is_skin(self) -> bool {
        self == Label::Skin
    }

    /// Whether this is [`Label::Cloth`].
    pub fn is_cloth(self) -> bool {
        self == Label::Cloth
    }

    /// Skin for `true`, cloth for `false`.
    pub fn from_skin(skin: bool) -> Self {
        if skin {
            Label::Skin
        } else {
            Label::Cloth
        }
    }

    /// The label's code in label files (0 skin, 1 cloth: the synthetic data's codes).
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// Indices of the cloth entries of `labels`: with per-vertex labels of an alignment, the
/// sources of the geodesic distance behind the skin weight g (Eq. 3, Fig. 3 b).
pub fn cloth_indices(labels: &[Label]) -> Vec<u32> {
    (0..labels.len() as u32)
        .filter(|&i| labels[i as usize].is_cloth())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_and_cloth_indices() {
        assert_eq!(Label::Skin.code(), 0);
        assert_eq!(Label::Cloth.code(), 1);
        assert_eq!(Label::default(), Label::Cloth);
        assert_eq!(Label::from_skin(true), Label::Skin);
        let labels = [Label::Skin, Label::Cloth, Label::Skin, Label::Cloth];
        assert_eq!(cloth_indices(&labels), vec![1, 3]);
    }
}
