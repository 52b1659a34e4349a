mod live;
mod stream;
