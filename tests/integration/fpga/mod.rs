mod cli;
mod model;
mod reference;
mod unavailable;
mod vectors;
mod ws;
