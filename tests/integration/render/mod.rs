mod cli;
mod cone;
mod golden;
mod shaders;
mod stability;
