mod cli;
mod model;
mod reference;
mod service;
mod unavailable;
mod vectors;
mod view;
mod ws;
