mod cli;
mod cone;
mod golden;
mod looks;
mod quality;
mod shaders;
mod stability;
