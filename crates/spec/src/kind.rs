//! The kinds of anchors and specs, on their own so that every module (errors included) can
//! name them without depending on the types they classify.

use serde::{Deserialize, Serialize};

/// Which kind an [`Anchor`](crate::Anchor) (or a [`Pose`](crate::Pose)) is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AnchorKind {
    /// The floor plane (x, y).
    Planar,
    /// 3D (x, y, z).
    Spatial,
}

impl std::fmt::Display for AnchorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            AnchorKind::Planar => "planar",
            AnchorKind::Spatial => "spatial",
        })
    }
}

/// The kind of a [`SymbolSpec`](crate::SymbolSpec).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpecKind {
    /// [`AreaSpec`](crate::AreaSpec).
    Area,
    /// [`ConeSpec`](crate::ConeSpec).
    Cone,
    /// [`ReachSpec`](crate::ReachSpec).
    Reach,
}

impl SpecKind {
    /// Every kind, in declaration order.
    pub const ALL: [SpecKind; 3] = [SpecKind::Area, SpecKind::Cone, SpecKind::Reach];

    /// The anchor kind a spec of this kind needs.
    pub fn anchor_kind(self) -> AnchorKind {
        match self {
            SpecKind::Area | SpecKind::Reach => AnchorKind::Planar,
            SpecKind::Cone => AnchorKind::Spatial,
        }
    }
}

impl std::fmt::Display for SpecKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SpecKind::Area => "area",
            SpecKind::Cone => "cone",
            SpecKind::Reach => "reach",
        })
    }
}
