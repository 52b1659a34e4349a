mod csv;
mod demo;
mod features;
mod model;
mod tracker;
