mod router;
mod server;
