//! A JSON body extractor whose rejections use our error shape (axum's default answers in
//! plain text): syntax errors 400, type/shape errors 422 naming the path that failed, a
//! body over [`super::params::MAX_BODY_BYTES`] 413 (the router's limit is the upload's).

use super::error::ApiError;
use axum::extract::{FromRequest, Request};
use axum::http::StatusCode;
use serde::de::DeserializeOwned;

pub struct JsonBody<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for JsonBody<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, _state: &S) -> Result<Self, Self::Rejection> {
        let limit = super::params::MAX_BODY_BYTES;
        let bytes = axum::body::to_bytes(req.into_body(), limit).await.map_err(|e| {
            // to_bytes reports the limit as a LengthLimitError somewhere in the error's sources
            let mut src: Option<&dyn std::error::Error> = Some(&e);
            while let Some(s) = src {
                if s.is::<http_body_util::LengthLimitError>() {
                    return ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, "too_large", format!("the body exceeds the limit of {limit} bytes"));
                }
                src = s.source();
            }
            ApiError::bad_request(format!("could not read the body: {e}"))
        })?;
        let de = &mut serde_json::Deserializer::from_slice(&bytes);
        match serde_path_to_error::deserialize::<_, T>(de) {
            Ok(v) => Ok(JsonBody(v)),
            Err(e) => {
                let field = e.path().to_string();
                let inner = e.into_inner();
                if inner.is_syntax() || inner.is_eof() {
                    Err(ApiError::new(StatusCode::BAD_REQUEST, "bad_json", format!("invalid JSON: {inner}")))
                } else {
                    Err(ApiError::invalid(if field == "." { "body".to_string() } else { field }, inner.to_string()))
                }
            }
        }
    }
}
