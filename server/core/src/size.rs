//! Frame sizes given as text ("640x360"), checked against a command's limit. One parser for
//! every command that takes `--size` (`render`, `fpga render`, the benches).

use crate::error::{Error, Result};

/// Parses `WxH` (or `WXH`); each side must be at least 1 and at most `max_w` x `max_h`.
/// `what` names the option in the error (e.g. `--size`).
pub fn parse_size(s: &str, what: &str, max_w: u32, max_h: u32) -> Result<(u32, u32)> {
    let bad = || Error::bad_input(what, format!("{s:?} is not WxH (e.g. 640x360)"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 || w > max_w || h > max_h {
        return Err(Error::bad_input(what, format!("{w}x{h}: must be from 1x1 to {max_w}x{max_h}")));
    }
    Ok((w, h))
}

#[cfg(test)]
mod tests {
    use super::parse_size;

    #[test]
    fn sizes_parse_within_the_limit_and_name_the_option_otherwise() {
        assert_eq!(parse_size("640x360", "--size", 640, 480).unwrap(), (640, 360));
        assert_eq!(parse_size(" 8 X 4 ", "--size", 640, 480).unwrap(), (8, 4));
        for bad in ["12", "0x10", "641x10", "10x481", "axb", ""] {
            let e = parse_size(bad, "--size", 640, 480).unwrap_err();
            assert!(e.is_bad_input() && e.to_string().starts_with("--size: "), "{bad}: {e}");
        }
    }
}
