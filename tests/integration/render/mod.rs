mod cli;
mod cone;
mod golden;
mod looks;
mod shaders;
mod stability;
