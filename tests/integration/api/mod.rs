mod hostile;
mod router;
mod server;
