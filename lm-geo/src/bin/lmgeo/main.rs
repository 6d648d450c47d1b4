//! `lmgeo IN.lmg [-o OUT.lm] [--models DIR] [--cell CELL] [--explain]`:
//! an LM-GEO program to plain LM (cli.md, lm-geo.md).

use clap::Parser;
// std's print macros panic on a closed or full stdout/stderr: `lm::cli`'s
// take their place in every module of the binary.
#[macro_use]
extern crate lm;

use lm_geo::program::{fmt_num, fmt_vec};
use lm_geo::{translate_path, Options};
use std::path::PathBuf;
use std::process::ExitCode;

// As for `lm`: a translation allocates many small names and nodes.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "lmgeo",
    version,
    about = "Geometric situations (LM-GEO) to plain LM"
)]
struct Cli {
    /// The LM-GEO program.
    input: PathBuf,
    /// Where the LM goes (default: standard output).
    #[arg(short = 'o')]
    output: Option<PathBuf>,
    /// A directory of `.geo` models, searched after the program's own.
    #[arg(long)]
    models: Option<PathBuf>,
    /// The cell file `CELLULE "x"` objects come from (default: cell.toml
    /// next to the program).
    #[arg(long)]
    cell: Option<PathBuf>,
    /// Also print each solved situation: transform, relations, DOF removed.
    #[arg(long)]
    explain: bool,
}

fn main() -> ExitCode {
    lm::cli::main(command)
}

fn command() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    match run(&cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("lmgeo: error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: &Cli) -> anyhow::Result<ExitCode> {
    let opts = Options {
        models_dir: cli.models.clone(),
        cell: cli.cell.clone(),
        ..Options::default()
    };
    let t = translate_path(&cli.input, &opts);
    eprint!("{}", lm::render::human(&t.sources, &t.diagnostics));
    if cli.explain {
        eprint!("{}", explain(&t));
    }
    let Some(lm) = &t.lm else {
        return Ok(ExitCode::from(1));
    };
    match &cli.output {
        Some(p) => std::fs::write(p, lm)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", p.display()))?,
        None => print!("{lm}"),
    }
    Ok(ExitCode::SUCCESS)
}

fn explain(t: &lm_geo::Translation) -> String {
    let mut out = String::new();
    let geo = &t.geometry;
    let arrays = t.arrays.clone().unwrap_or(lm_geo::codegen::ArrayNames {
        objects: "OBJET".into(),
        situations: "SITUATION".into(),
    });
    for o in &geo.objects {
        out.push_str(&format!(
            "{}({}) = {}\n",
            arrays.objects, o.index, o.spelling
        ));
    }
    for s in &geo.situations {
        let Some(sol) = &s.solution else {
            out.push_str(&format!("situation {}: not solved\n", s.spelling));
            continue;
        };
        let tr = &sol.placed_in_reference;
        out.push_str(&format!(
            "situation {} = {}({}): {} in the frame of {}\n",
            s.spelling, arrays.situations, s.index, s.placed, s.reference
        ));
        out.push_str(&format!(
            "  T = {}\n  translation {} mm, rotation {} rad about {}\n",
            lm_geo::codegen::trsf_literal(tr),
            fmt_vec(&tr.translation.vector),
            fmt_num(tr.rotation.angle()),
            tr.rotation
                .axis()
                .map(|a| fmt_vec(&a.into_inner()))
                .unwrap_or_else(|| "(none)".into())
        ));
        for (i, (r, k)) in s.relations.iter().zip(&sol.removed).enumerate() {
            out.push_str(&format!("  {}. {r}  — removes {k} DOF\n", i + 1));
        }
        if let Some(a) = sol.symmetry_pick {
            out.push_str(&format!(
                "  the turn about the SYMETRIE axis is no freedom: picked {} rad, nearest the identity\n",
                fmt_num(a)
            ));
        }
        out.push_str("  solved in closed form (rotation from the direction equations, translation by least squares); no numerical fallback\n");
    }
    out
}
