//! A contact sheet: equally sized RGBA tiles in a grid, each labelled (`raybeat render
//! --sheet` lays out every scene under every mood configuration; docs/looks.png).

use super::label::draw_label;

/// Pixels between tiles and around the sheet.
const GUTTER: u32 = 2;
const GUTTER_GREY: u8 = 24;

pub struct Tile {
    pub rgba: Vec<u8>,
    pub label: String,
}

/// A sheet of `tiles` (each `tile_w` x `tile_h`), `cols` per row, in reading order; returns
/// (width, height, RGBA).
pub fn compose(tiles: &[Tile], cols: u32, tile_w: u32, tile_h: u32) -> (u32, u32, Vec<u8>) {
    let cols = cols.max(1);
    let rows = (tiles.len() as u32).div_ceil(cols).max(1);
    let (w, h) = (GUTTER + cols * (tile_w + GUTTER), GUTTER + rows * (tile_h + GUTTER));
    let mut out = vec![GUTTER_GREY; (w * h * 4) as usize];
    out.chunks_exact_mut(4).for_each(|p| p[3] = 255);
    for (k, tile) in tiles.iter().enumerate() {
        let (col, row) = (k as u32 % cols, k as u32 / cols);
        let (x0, y0) = (GUTTER + col * (tile_w + GUTTER), GUTTER + row * (tile_h + GUTTER));
        for y in 0..tile_h {
            let src = (y * tile_w * 4) as usize;
            let dst = (((y0 + y) * w + x0) * 4) as usize;
            let n = (tile_w * 4) as usize;
            if let Some(line) = tile.rgba.get(src..src + n) {
                out[dst..dst + n].copy_from_slice(line);
            }
        }
        draw_label(&mut out, w, h, x0 + 2, y0 + 2, &tile.label, 1);
    }
    (w, h, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_land_in_reading_order_between_gutters() {
        let tile = |v: u8| Tile { rgba: vec![v; 8 * 4 * 4], label: String::new() };
        let (w, h, img) = compose(&[tile(100), tile(150), tile(250)], 2, 8, 4);
        assert_eq!((w, h), (2 + 2 * 10, 2 + 2 * 6));
        let px = |x: u32, y: u32| img[(4 * (y * w + x)) as usize];
        assert_eq!(px(0, 0), GUTTER_GREY);
        assert_eq!(px(2 + 7, 2 + 3), 100); // last pixel of tile 0 (the label band is top-left)
        assert_eq!(px(12 + 7, 2 + 3), 150);
        assert_eq!(px(2 + 7, 8 + 3), 250);
        assert_eq!(px(12 + 7, 8 + 3), GUTTER_GREY, "no fourth tile");
    }
}
