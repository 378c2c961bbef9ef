//! The EGL side: a surfaceless display and a desktop OpenGL 3.3 core context, current on
//! this thread with no surface (EGL_KHR_surfaceless_context). libEGL.so.1 is opened at run
//! time (khronos-egl's `dynamic` feature), so nothing links against it at build time.
//!
//! [`Egl::new`] returns the context and the GL functions loaded from it; [`Egl::destroy`]
//! releases and destroys the context and closes the display, after every GL object is gone.

use std::ffi::c_void;

use anyhow::{anyhow, bail, ensure, Context as _, Result};
use glow::HasContext;
use khronos_egl as egl;

/// `EGL_PLATFORM_SURFACELESS_MESA` (EGL_MESA_platform_surfaceless): a display with no window
/// system behind it, only offscreen rendering.
const PLATFORM_SURFACELESS_MESA: egl::Enum = 0x31DD;

/// The EGL display and the OpenGL context, current on this thread from `new` to `destroy`.
pub struct Egl {
    instance: Instance,
    display: egl::Display,
    context: egl::Context,
}

/// The EGL entry points of libglvnd's libEGL.so.1, loaded at run time.
type Instance = egl::DynamicInstance<egl::EGL1_5>;

impl Egl {
    /// Loads libEGL.so.1, opens the surfaceless display, creates a desktop OpenGL 3.3 core
    /// context and makes it current with no surface; returns the GL functions loaded from it.
    pub fn new() -> Result<(Self, glow::Context)> {
        // SAFETY: loading libEGL runs its initialisers; libglvnd's have no preconditions.
        let instance = unsafe { Instance::load_required() }
            .map_err(|e| anyhow!("cannot load libEGL.so.1 with EGL 1.5 (libegl1): {e}"))?;
        let display = open_surfaceless_display(&instance)?;
        let context = create_core_context(&instance, display)?;
        // No draw or read surface (EGL_KHR_surfaceless_context): we render into an FBO.
        instance
            .make_current(display, None, None, Some(context))
            .context("eglMakeCurrent (surfaceless)")?;
        // SAFETY: the context is current on this thread, and eglGetProcAddress returns
        // functions of the current context's API (EGL 1.5 includes core GL functions).
        let gl = unsafe {
            glow::Context::from_loader_function_cstr(|name| {
                name.to_str()
                    .ok()
                    .and_then(|name| instance.get_proc_address(name))
                    .map_or(std::ptr::null(), |f| f as *const c_void)
            })
        };
        let egl = Self {
            instance,
            display,
            context,
        };
        Ok((egl, gl))
    }

    /// Releases and destroys the context and closes the display. Every GL object must be
    /// deleted first (dropping `gl` deletes nothing).
    pub fn destroy(self) -> Result<()> {
        self.instance
            .make_current(self.display, None, None, None)
            .context("eglMakeCurrent (release)")?;
        self.instance
            .destroy_context(self.display, self.context)
            .context("eglDestroyContext")?;
        self.instance
            .terminate(self.display)
            .context("eglTerminate")?;
        Ok(())
    }
}

/// eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA) + eglInitialize, checking the two
/// extensions the bench relies on.
fn open_surfaceless_display(instance: &Instance) -> Result<egl::Display> {
    let client_extensions = extensions(instance, None);
    ensure!(
        has_extension(&client_extensions, "EGL_MESA_platform_surfaceless"),
        "EGL has no EGL_MESA_platform_surfaceless (is libegl-mesa0 installed?)"
    );
    // SAFETY: the surfaceless platform takes EGL_DEFAULT_DISPLAY as its native display.
    let display = unsafe {
        instance.get_platform_display(
            PLATFORM_SURFACELESS_MESA,
            egl::DEFAULT_DISPLAY,
            &[egl::ATTRIB_NONE],
        )
    }
    .context("eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA)")?;
    instance.initialize(display).context("eglInitialize")?;
    ensure!(
        has_extension(
            &extensions(instance, Some(display)),
            "EGL_KHR_surfaceless_context"
        ),
        "the EGL display has no EGL_KHR_surfaceless_context"
    );
    Ok(display)
}

/// eglBindAPI(EGL_OPENGL_API) and an OpenGL 3.3 core profile context.
fn create_core_context(instance: &Instance, display: egl::Display) -> Result<egl::Context> {
    instance.bind_api(egl::OPENGL_API).context("eglBindAPI")?;
    let config_attributes = [
        // Any surface type: there will be no surface (the default asks for a window, which
        // the surfaceless platform has none of).
        egl::SURFACE_TYPE,
        0,
        egl::RENDERABLE_TYPE,
        egl::OPENGL_BIT,
        egl::NONE,
    ];
    let config = instance
        .choose_first_config(display, &config_attributes)
        .context("eglChooseConfig")?
        .ok_or_else(|| anyhow!("no EGL config renders desktop OpenGL"))?;
    let context_attributes = [
        egl::CONTEXT_MAJOR_VERSION,
        3,
        egl::CONTEXT_MINOR_VERSION,
        3,
        egl::CONTEXT_OPENGL_PROFILE_MASK,
        egl::CONTEXT_OPENGL_CORE_PROFILE_BIT,
        egl::NONE,
    ];
    instance
        .create_context(display, config, None, &context_attributes)
        .context("eglCreateContext (OpenGL 3.3 core)")
}

/// The extension string of the client (`None`) or of a display; empty if there is none.
fn extensions(instance: &Instance, display: Option<egl::Display>) -> String {
    instance
        .query_string(display, egl::EXTENSIONS)
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn has_extension(list: &str, name: &str) -> bool {
    list.split_ascii_whitespace().any(|e| e == name)
}

/// GL_RENDERER and GL_VERSION, printed; an error unless the renderer is llvmpipe (or the
/// caller accepts any).
pub fn identify(gl: &glow::Context, any_renderer: bool) -> Result<(String, String)> {
    // SAFETY: context current.
    let (renderer, version) = unsafe {
        (
            gl.get_parameter_string(glow::RENDERER),
            gl.get_parameter_string(glow::VERSION),
        )
    };
    println!("OpenGL reference: GL_RENDERER = {renderer}; GL_VERSION = {version}");
    if !renderer.contains("llvmpipe") && !any_renderer {
        bail!(
            "GL_RENDERER is {renderer:?}, not llvmpipe: this would not compare with lavapipe on \
             the same Mesa (set VKPHONG_GL_ANY_RENDERER=1 to run anyway)"
        );
    }
    Ok((renderer, format!("OpenGL {version}")))
}
