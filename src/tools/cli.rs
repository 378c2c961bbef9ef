//! Command-line options shared by `vkphong render` and `vkphong window`, and how they become
//! a [`Scene`] (with [`SceneArgs::build`]) and the window's [`MeshSource`].
//!
//! The library side of the command line: the binary, the example and the tests parse scenes
//! with it. The renderer (`scene`, `window`, `vulkan`) never sees these types, nor clap: its
//! enums name their values themselves ([`Named`]), and [`named`] makes any of them a clap
//! value, each value's line of help in `--help`, so no mirror enum has to be kept in step.

use std::ffi::OsStr;
use std::marker::PhantomData;
use std::path::PathBuf;
use std::sync::Arc;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::error::ErrorKind;
use clap::Args;
use glam::Vec3;

use crate::error::Result;
use crate::mesh;
use crate::names::Named;
use crate::scene::{
    Camera, ClusterCull, CullMode, DebugView, Light, Material, MeshSource, NormalMatrixMode, Scene,
    SceneKind, ShadingModel, SphereDetail, Terms, Transform,
};

/// Scene, camera, model, light and material options.
#[derive(Args, Clone, Debug)]
pub struct SceneArgs {
    /// Built-in scene to draw.
    #[arg(long, value_parser = named::<SceneKind>(), default_value = "sphere", conflicts_with = "mesh")]
    pub scene: SceneKind,
    /// Draw a Wavefront OBJ file.
    ///
    /// Instead of a built-in scene; normals are computed if the file has none.
    #[arg(long, value_name = "PATH.obj")]
    pub mesh: Option<PathBuf>,
    /// Keep the OBJ's own coordinates (default: centre it and scale it to fit [-1, 1]).
    #[arg(long, requires = "mesh")]
    pub no_fit: bool,
    /// Sphere: segments around.
    #[arg(long, default_value_t = 100)]
    pub segments: u32,
    /// Sphere: rings from pole to pole.
    #[arg(long, default_value_t = 100)]
    pub rings: u32,

    /// Camera position (the default frames the whole sphere).
    #[arg(long, value_name = "X,Y,Z", default_value = "0,0,4", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Vec3,
    /// Point the camera looks at.
    #[arg(long, value_name = "X,Y,Z", default_value = "0,0,0", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Vec3,
    /// Camera up direction.
    #[arg(long, value_name = "X,Y,Z", default_value = "0,1,0", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub up: Vec3,
    /// Vertical field of view, degrees.
    #[arg(long, default_value_t = 60.0, value_parser = parse_f32, allow_hyphen_values = true)]
    pub fov: f32,
    /// Near clipping distance.
    #[arg(long, default_value_t = 0.1, value_parser = parse_f32, allow_hyphen_values = true)]
    pub near: f32,
    /// Far clipping distance.
    #[arg(long, default_value_t = 10.0, value_parser = parse_f32, allow_hyphen_values = true)]
    pub far: f32,

    /// Model scale per axis (model = T · Rz · Ry · Rx · S).
    #[arg(long, value_name = "X,Y,Z", default_value = "1,1,1", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub scale: Vec3,
    /// Model rotation in degrees about X, then Y, then Z.
    #[arg(long, value_name = "X,Y,Z", default_value = "0,0,0", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub rotate: Vec3,
    /// Model translation.
    #[arg(long, value_name = "X,Y,Z", default_value = "0,0,0", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub translate: Vec3,

    /// Light position, world space (`LightPosition`).
    #[arg(long, value_name = "X,Y,Z", default_value = "2,2,2", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub light: Vec3,
    /// Light colour Ip (`LightColor`).
    #[arg(long, value_name = "R,G,B", default_value = "1,1,1", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub light_color: Vec3,
    /// Ambient light colour Ia (`AmbientLightColor`).
    #[arg(long, value_name = "R,G,B", default_value = "1,1,1", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub ambient_light: Vec3,
    /// Ambient reflectance ka (`AmbientColor`).
    #[arg(long, value_name = "R,G,B", default_value = "0.1,0.1,0.1", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub ambient: Vec3,
    /// Diffuse reflectance kd (`DiffuseColor`).
    #[arg(long, value_name = "R,G,B", default_value = "0.8,0.3,0.2", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub diffuse: Vec3,
    /// Specular reflectance ks (`SpecularColor`).
    #[arg(long, value_name = "R,G,B", default_value = "0.5,0.5,0.5", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub specular: Vec3,
    /// Specular exponent n (`Shininess`), >= 0.
    #[arg(long, default_value_t = 32.0, value_parser = parse_f32, allow_hyphen_values = true)]
    pub shininess: f32,
    /// Clear colour.
    #[arg(long, value_name = "R,G,B", default_value = "0.05,0.05,0.08", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub background: Vec3,
    /// Which Phong terms to add, comma-separated: ambient,diffuse,specular.
    #[arg(long, default_value = "ambient,diffuse,specular", value_parser = parse_terms)]
    pub terms: Terms,
    /// Face culling.
    ///
    /// Default: none for the triangle scenes, back for closed meshes.
    #[arg(long, value_parser = named::<CullMode>())]
    pub cull: Option<CullMode>,
    /// Skip, on the CPU, clusters of triangles that all face away.
    ///
    /// With --cull back only; the same image, less work. auto does it for meshes of 50,000
    /// triangles or more.
    #[arg(long, value_parser = named::<ClusterCull>(), default_value = "auto")]
    pub cluster_cull: ClusterCull,

    /// Shading model: Phong per fragment, Gouraud per vertex, Blinn-Phong half-vector
    /// specular, or flat (one normal per triangle).
    #[arg(long, value_parser = named::<ShadingModel>(), default_value = "phong")]
    pub shading: ShadingModel,
    /// What the image shows: the shaded colour, or the normal (0.5·N + 0.5), max(N·L, 0),
    /// the specular cosine max(R·V, 0), or linear depth between --near and --far.
    #[arg(long, value_parser = named::<DebugView>(), default_value = "shaded")]
    pub view: DebugView,
    /// How normals reach world space: the inverse transpose of the model matrix, or the model
    /// matrix itself (wrong under non-uniform --scale; there to show why).
    #[arg(long, value_parser = named::<NormalMatrixMode>(), default_value = "inverse-transpose")]
    pub normal_matrix: NormalMatrixMode,
}

impl SceneArgs {
    /// Where the mesh comes from: `--mesh`, or the built-in `--scene`.
    pub fn mesh_source(&self) -> MeshSource {
        match &self.mesh {
            Some(path) => MeshSource::File(path.clone()),
            None => MeshSource::Builtin(self.scene),
        }
    }

    /// `--segments` and `--rings`.
    pub fn sphere(&self) -> SphereDetail {
        SphereDetail {
            segments: self.segments,
            rings: self.rings,
        }
    }

    /// Builds (and loads, for `--mesh`) the scene these options describe.
    pub fn build(&self) -> Result<Scene> {
        let (mesh, default_cull) = match self.mesh_source() {
            MeshSource::File(path) => {
                let mut mesh = mesh::load_obj(&path)?;
                if !self.no_fit {
                    mesh::fit_to_unit(&mut mesh)?;
                }
                (mesh, CullMode::Back)
            }
            MeshSource::Builtin(kind) => kind.build(self.sphere())?,
        };
        let scene = Scene {
            mesh: Arc::new(mesh),
            camera: Camera {
                eye: self.eye,
                target: self.target,
                up: self.up,
                fov_y_degrees: self.fov,
                near: self.near,
                far: self.far,
            },
            model: Transform {
                scale: self.scale,
                rotate_degrees: self.rotate,
                translate: self.translate,
            },
            light: Light {
                position: self.light,
                color: self.light_color,
                ambient: self.ambient_light,
            },
            light_model: crate::scene::LightModel::Point,
            material: Material {
                ambient: self.ambient,
                diffuse: self.diffuse,
                specular: self.specular,
                shininess: self.shininess,
            },
            terms: self.terms,
            cull: self.cull.unwrap_or(default_cull),
            cluster_cull: self.cluster_cull,
            background: self.background,
            normal_matrix_mode: self.normal_matrix,
            shading_model: self.shading,
            view: self.view,
        };
        scene.validate()?;
        Ok(scene)
    }
}

/// clap's value parser for a [`Named`] enum: `#[arg(long, value_parser = named::<CullMode>())]`.
pub fn named<T: Named + Send + Sync>() -> NamedValueParser<T> {
    NamedValueParser(PhantomData)
}

/// See [`named`]. Accepts the names of [`Named::ALL`], lists them with their help in `--help`,
/// and words any other word's error as clap does for an enum of its own: `invalid value 'toon'
/// for '--shading <SHADING>'`, the possible values, a similar one.
#[derive(Clone, Copy, Debug)]
pub struct NamedValueParser<T>(PhantomData<fn() -> T>);

impl<T: Named> NamedValueParser<T> {
    fn values() -> impl Iterator<Item = (T, PossibleValue)> {
        (T::ALL.iter()).map(|&value| (value, PossibleValue::new(value.name()).help(value.help())))
    }
}

impl<T: Named + Send + Sync> TypedValueParser for NamedValueParser<T> {
    type Value = T;

    fn parse_ref(
        &self,
        command: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> std::result::Result<T, clap::Error> {
        let ignore_case = arg.is_some_and(clap::Arg::is_ignore_case_set);
        let word = value.to_string_lossy();
        if let Some((value, _)) = Self::values().find(|(_, name)| name.matches(&word, ignore_case))
        {
            return Ok(value);
        }
        // clap's parser of plain names words the error (clap builds it from parts it keeps
        // private). A word that is not UTF-8 arrives lossily, as clap's enums report it.
        let names = PossibleValuesParser::new(Self::values().map(|(_, name)| name));
        let error = names
            .parse_ref(command, arg, OsStr::new(word.as_ref()))
            .err();
        Err(error.unwrap_or_else(|| clap::Error::new(ErrorKind::InvalidValue).with_cmd(command)))
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(Self::values().map(|(_, name)| name)))
    }
}

/// Parses `x,y,z` (three finite numbers; negative values welcome).
pub fn parse_vec3(text: &str) -> std::result::Result<Vec3, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers x,y,z, got {text:?}"
        ));
    }
    let mut values = [0.0f32; 3];
    for (value, part) in values.iter_mut().zip(&parts) {
        *value = parse_f32(part)?;
    }
    Ok(Vec3::from_array(values))
}

/// Parses one finite number.
pub fn parse_f32(text: &str) -> std::result::Result<f32, String> {
    let value: f32 = text
        .trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a number"))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("{text:?} is not a finite number"))
    }
}

/// Parses `ambient,diffuse,specular` (any non-empty subset, any order).
pub fn parse_terms(text: &str) -> std::result::Result<Terms, String> {
    let mut terms = Terms {
        ambient: false,
        diffuse: false,
        specular: false,
    };
    for word in text.split(',').map(str::trim) {
        match word {
            "ambient" => terms.ambient = true,
            "diffuse" => terms.diffuse = true,
            "specular" => terms.specular = true,
            "all" => terms = Terms::ALL,
            other => {
                return Err(format!(
                "unknown term {other:?}; use ambient, diffuse, specular (comma-separated) or all"
            ))
            }
        }
    }
    Ok(terms)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_parse_with_negative_values_and_reject_junk() {
        assert_eq!(parse_vec3("-2,3,2"), Ok(Vec3::new(-2.0, 3.0, 2.0)));
        assert_eq!(parse_vec3(" 1, -0.5 ,3"), Ok(Vec3::new(1.0, -0.5, 3.0)));
        assert!(parse_vec3("1,2").is_err());
        assert!(parse_vec3("1,2,3,4").is_err());
        assert!(parse_vec3("1,x,3").is_err());
        assert!(parse_vec3("1,nan,3").is_err());
        assert!(parse_vec3("inf,0,0").is_err());
    }

    #[test]
    fn terms_parse() {
        assert_eq!(parse_terms("specular"), Ok(Terms::SPECULAR));
        assert_eq!(parse_terms("diffuse,ambient").map(Terms::mask), Ok(3));
        assert!(parse_terms("shiny").is_err());
    }
}
