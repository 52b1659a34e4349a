//! Every scene under every mood configuration looks designed (issue 19): at 320x180, the
//! contact sheet's size, each render spans >= 40% of the luma range (1st-99th percentile),
//! keeps its weakest channel's mean >= 25% of its strongest and is not grey (Hasler-Süsstrunk
//! colourfulness >= 15). The channel kill this replaced spanned 10-18% with two channels at
//! 0%. The frame is the synthetic one at 7.6 s (as the goldens), with the configuration set
//! in full and the rig settled over the 2 s before it.

use crate::support::render::{frame, renderer};
use raybeat_core::mood::configs::{config_name, configuration, CONFIG_COUNT};
use raybeat_core::scene::catalog;
use raybeat_lab::render::looks::Looks;
use raybeat_render::RenderOptions;

const T: f64 = 7.6;

#[test]
fn every_scene_under_every_configuration_spans_the_range_in_colour() {
    let Some(mut r) = renderer() else { return };
    let mut failures = Vec::new();
    for def in &catalog().scenes {
        for id in 0..CONFIG_COUNT {
            let mut f = frame(&def.name, T);
            f.visual = configuration(id);
            let img = r.render(&def.name, &f, 320, 180, &RenderOptions::default()).unwrap();
            let looks = Looks::of(&img.rgba);
            let missed = looks.shortfalls();
            println!("{} {}: span {:.2}, balance {:.2}, M {:.1}", def.name, config_name(id), looks.luma_span(), looks.channel_balance(), looks.colourfulness);
            if !missed.is_empty() {
                failures.push(format!("{} {}: {}", def.name, config_name(id), missed.join("; ")));
            }
        }
    }
    assert!(failures.is_empty(), "{} of {} renders miss a target:\n{}", failures.len(), catalog().scenes.len() * CONFIG_COUNT as usize, failures.join("\n"));
}

/// The FPGA's channel enables stay in the frame for the FPGA, but the WebGPU picture ignores
/// them: a configuration with green and blue switched off still renders all three channels.
#[test]
fn channel_enables_do_not_reach_the_webgpu_picture() {
    let Some(mut r) = renderer() else { return };
    let mut f = frame("menger", T);
    f.visual = configuration(4);
    assert_eq!(f.visual.channels, [true, false, false, true], "angry-high is the source's red-only configuration");
    let img = r.render("menger", &f, 160, 90, &RenderOptions::default()).unwrap();
    let looks = Looks::of(&img.rgba);
    assert!(looks.channel_balance() >= 0.25, "{looks:?}");
}
