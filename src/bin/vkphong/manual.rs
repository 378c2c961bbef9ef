//! `vkphong completions SHELL` and `vkphong man`: the shell's completion script and the man
//! page, both written by clap from the same description of the command line that parses it,
//! so neither can fall behind an option.

use clap::CommandFactory;

use crate::args::{Cli, CompletionsArgs, ManArgs};

pub fn completions(args: CompletionsArgs) -> anyhow::Result<()> {
    let mut command = Cli::command();
    clap_complete::generate(args.shell, &mut command, "vkphong", &mut std::io::stdout());
    Ok(())
}

pub fn man(args: ManArgs) -> anyhow::Result<()> {
    let command = Cli::command();
    match &args.out_dir {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(|cause| io_error(dir, cause))?;
            clap_mangen::generate_to(command, dir).map_err(|cause| io_error(dir, cause))?;
            log::info!("wrote the man pages to {}", dir.display());
        }
        None => clap_mangen::Man::new(command).render(&mut std::io::stdout())?,
    }
    Ok(())
}

fn io_error(path: &std::path::Path, cause: std::io::Error) -> vkphong::Error {
    vkphong::Error::Io {
        path: path.display().to_string(),
        cause,
    }
}
