//! The light, the material, and which terms of the Phong sum are added.

use glam::Vec3;

/// A point light plus the ambient light of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// `LightPosition`, world space.
    pub position: Vec3,
    /// `LightColor` (Ip).
    pub color: Vec3,
    /// `AmbientLightColor` (Ia).
    pub ambient: Vec3,
}

impl Default for Light {
    fn default() -> Self {
        Self {
            position: Vec3::new(2.0, 2.0, 2.0),
            color: Vec3::ONE,
            ambient: Vec3::ONE,
        }
    }
}

/// Phong material coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// `AmbientColor` (ka).
    pub ambient: Vec3,
    /// `DiffuseColor` (kd).
    pub diffuse: Vec3,
    /// `SpecularColor` (ks).
    pub specular: Vec3,
    /// `Shininess` (n), ≥ 0.
    pub shininess: f32,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            ambient: Vec3::splat(0.1),
            diffuse: Vec3::new(0.8, 0.3, 0.2),
            specular: Vec3::splat(0.5),
            shininess: 32.0,
        }
    }
}

/// Which terms of the Phong sum are added (the `TermMask` uniform).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Terms {
    /// Ia·ka.
    pub ambient: bool,
    /// Ip·kd·(N·L).
    pub diffuse: bool,
    /// Ip·ks·(R·V)^n.
    pub specular: bool,
}

impl Terms {
    /// All three terms: the full Phong model.
    pub const ALL: Terms = Terms {
        ambient: true,
        diffuse: true,
        specular: true,
    };
    /// No term: black.
    pub const NONE: Terms = Terms {
        ambient: false,
        diffuse: false,
        specular: false,
    };
    /// Ambient term only.
    pub const AMBIENT: Terms = Terms {
        ambient: true,
        diffuse: false,
        specular: false,
    };
    /// Diffuse term only.
    pub const DIFFUSE: Terms = Terms {
        ambient: false,
        diffuse: true,
        specular: false,
    };
    /// Specular term only.
    pub const SPECULAR: Terms = Terms {
        ambient: false,
        diffuse: false,
        specular: true,
    };

    /// The bit mask the shader tests: ambient = 1, diffuse = 2, specular = 4.
    pub fn mask(self) -> u32 {
        u32::from(self.ambient) | u32::from(self.diffuse) << 1 | u32::from(self.specular) << 2
    }
}

impl Default for Terms {
    fn default() -> Self {
        Terms::ALL
    }
}
