mod cli;
mod model;
mod unavailable;
mod vectors;
mod ws;
