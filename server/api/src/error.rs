//! REST error responses: `{"error": {"code", "message", "field"?}}` with a fitting status.

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;

#[derive(Debug, Clone, Serialize, utoipa::ToSchema)]
pub struct ErrorBody {
    /// Machine-readable code, e.g. `not_found`, `invalid_param`, `unsupported_media`.
    pub code: String,
    /// One sentence for a person.
    pub message: String,
    /// The request field at fault, when one is (e.g. `overrides.fold`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
}

#[derive(Debug)]
pub struct ApiError {
    pub status: StatusCode,
    pub body: ErrorBody,
}

impl ApiError {
    pub fn new(status: StatusCode, code: &str, message: impl Into<String>) -> Self {
        ApiError { status, body: ErrorBody { code: code.into(), message: message.into(), field: None } }
    }
    pub fn not_found(what: impl Into<String>) -> Self {
        Self::new(StatusCode::NOT_FOUND, "not_found", what)
    }
    pub fn bad_request(message: impl Into<String>) -> Self {
        Self::new(StatusCode::BAD_REQUEST, "bad_request", message)
    }
    /// 422: the request parsed but a value is out of range or unknown.
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        let field = field.into();
        let mut e = Self::new(StatusCode::UNPROCESSABLE_ENTITY, "invalid_param", format!("{field}: {}", reason.into()));
        e.body.field = Some(field);
        e
    }
    pub fn internal(message: impl Into<String>) -> Self {
        Self::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", message)
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        #[derive(Serialize)]
        struct Wrapper {
            error: ErrorBody,
        }
        (self.status, Json(Wrapper { error: self.body })).into_response()
    }
}

impl From<raybeat_core::Error> for ApiError {
    fn from(e: raybeat_core::Error) -> Self {
        match &e {
            raybeat_core::Error::OverLimit { code, .. } => ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, code, e.to_string()),
            raybeat_core::Error::BadInput { .. } => ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, "bad_input", e.to_string()),
            raybeat_core::Error::Busy(_) => ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "busy", e.to_string()),
            raybeat_core::Error::Unavailable(_) => ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "unavailable", e.to_string()),
            _ => ApiError::internal(e.to_string()),
        }
    }
}

/// At most this much of a client's text is echoed in an error (a name can be megabytes).
pub fn clip(s: &str) -> String {
    const MAX: usize = 80;
    if s.len() <= MAX {
        return s.to_string();
    }
    let cut = (0..=MAX).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0);
    format!("{}… ({} bytes)", &s[..cut], s.len())
}

pub type ApiResult<T> = Result<T, ApiError>;
