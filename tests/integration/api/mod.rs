mod hostile;
mod library;
mod router;
mod server;
