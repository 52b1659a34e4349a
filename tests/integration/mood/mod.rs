mod csv;
mod features;
mod model;
mod tracker;
