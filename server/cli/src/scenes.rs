//! `raybeat scenes`: list the scene catalog (or print it as JSON, or the Globals layout).

use clap::Args;
use raybeat_render::uniforms::fields_markdown;
use raybeat_core::scene::catalog;

#[derive(Args, Debug)]
pub struct ScenesArgs {
    /// Print the catalog JSON (what the page reads).
    #[arg(long)]
    pub json: bool,
    /// Print the Globals uniform layout as a Markdown table.
    #[arg(long)]
    pub globals: bool,
}

pub fn run(args: ScenesArgs) -> anyhow::Result<()> {
    if args.globals {
        print!("{}", fields_markdown());
        return Ok(());
    }
    let cat = catalog();
    if args.json {
        println!("{}", serde_json::to_string_pretty(cat)?);
        return Ok(());
    }
    for s in &cat.scenes {
        println!("{:<18} {:<6} L<={:<4} {}", s.name, if s.open { "open" } else { "closed" }, s.lipschitz, s.description);
        for p in &s.params {
            let d = &p.driver;
            let driver = if d.source == "const" {
                "fixed".to_string()
            } else {
                format!("{} x {} + {}, smoothing {} s", d.source, d.gain, d.offset, d.smoothing_s)
            };
            println!("    {:<10} {:>9} .. {:<9} default {:<6} {:<10} <- {}", p.name, p.min, p.max, p.default, p.unit, driver);
        }
    }
    Ok(())
}
