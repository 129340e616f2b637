//! Skin/cloth segmentation of scan points from colour (section 4: "if the scans have color
//! information, we use it to split the scan vertices into two sets: the skin and the cloth",
//! after ClothCap's per-label appearance models and an MRF on the alignment over time).
//!
//! Data flows one way through one file per job: [`input`] holds a frame's points and colours,
//! [`attach`] ties points to alignment vertices, [`colour_space`] turns sRGB into CIELAB,
//! [`colour_table`] keeps each distinct colour once, [`seeds`] names the face and hands,
//! [`samples`] picks the points that teach the colour models, [`kmeans`] and [`gmm`] fit colour
//! mixtures, [`appearance`] learns skin and cloth models for the sequence, [`mrf`] smooths
//! vertex labels over the surface and time with an exact minimum cut ([`maxflow`],
//! Boykov-Kolmogorov), [`propagate`] carries labels back to points, and [`api`] runs it all:
//! [`segment_sequence`]. Without colour, everything is cloth. Method, weights and
//! measured accuracy: `docs/segmentation.md`.
//!
//! Plain single-threaded computation with no file system (runs in the browser's worker as is).
//! Deterministic: seeded initialisations and integer max-flow.

pub mod api;
pub mod appearance;
pub mod attach;
pub mod colour_space;
pub mod colour_table;
pub mod error;
pub mod gmm;
pub mod input;
pub mod kmeans;
pub mod label;
pub mod maxflow;
pub mod mrf;
pub mod propagate;
pub mod samples;
pub mod seeds;

pub use api::{segment_sequence, AllClothReason, SegmentMode, SegmentOptions, Segmentation};
pub use appearance::{AppearanceModel, AppearanceOptions};
pub use attach::UNATTACHED;
pub use error::SegmentError;
pub use input::{Colours, FrameColours};
pub use label::{cloth_indices, Label};
pub use mrf::MrfWeights;
pub use propagate::PointOverride;
