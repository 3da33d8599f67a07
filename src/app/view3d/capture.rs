//! Pictures of the 3D view rendered offscreen: the view's own pipelines draw the frame's geometry
//! a second time into a texture `scale` times the view's pixel size (lines and markers scaled
//! with it, so the picture is the view at a higher resolution), which is copied into a buffer
//! and read back. Natively the read-back waits for the GPU inside the frame; in the browser the
//! buffer's mapping resolves later and a following frame collects it. The egui text drawn over
//! the view (axis letters, the hint line, the buttons) is not part of the picture.
//!
//! State flow (one [`Capture`] per view, shared with the paint callback):
//! `Idle → Requested → Pending (browser only) → Done → Idle` (taken by [`Capture::take`]).

use std::sync::{Arc, Mutex};

use egui_wgpu::wgpu;

/// A captured picture: straight (non-premultiplied) sRGB RGBA, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width [px].
    pub width: u32,
    /// Height [px].
    pub height: u32,
    /// `width · height · 4` bytes.
    pub rgba: Vec<u8>,
}

impl Image {
    /// The picture as a PNG file (8-bit RGBA).
    ///
    /// # Errors
    /// The encoder's message (it fails only on inconsistent sizes).
    pub fn to_png(&self) -> Result<Vec<u8>, String> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().map_err(|e| format!("PNG header: {e}"))?;
            writer
                .write_image_data(&self.rgba)
                .map_err(|e| format!("PNG pixels: {e}"))?;
        }
        Ok(out)
    }
}

/// A texture read back into a buffer, waiting for its mapping (browser) or already mapped.
pub(super) struct Readback {
    pub buffer: wgpu::Buffer,
    pub width: u32,
    pub height: u32,
    /// Bytes per row in the buffer (a multiple of 256, as copies require).
    pub padded_bytes_per_row: u32,
    /// The texture stores blue first (Bgra8*).
    pub bgra: bool,
    /// Set by the mapping callback.
    pub mapped: Arc<Mutex<Option<Result<(), String>>>>,
}

/// Where a capture is.
#[derive(Default)]
pub(super) enum State {
    /// Nothing asked for.
    #[default]
    Idle,
    /// The next painted frame renders the picture at `scale` × the view's pixels.
    Requested { scale: u32 },
    /// Rendered and copied; the buffer's mapping has not resolved yet (browser).
    Pending(Readback),
    /// The picture, or why there is none.
    Done(Result<Image, String>),
}

/// The capture state of one view, shared between the view and its paint callback.
#[derive(Clone, Default)]
pub struct Capture(pub(super) Arc<Mutex<State>>);

impl std::fmt::Debug for Capture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let state = match self.0.lock().as_deref() {
            Ok(State::Idle) => "idle",
            Ok(State::Requested { .. }) => "requested",
            Ok(State::Pending(_)) => "pending",
            Ok(State::Done(_)) => "done",
            Err(_) => "poisoned",
        };
        write!(f, "Capture({state})")
    }
}

impl Capture {
    /// Ask for a picture at `scale` × the view's pixel size on the next painted frame; a capture
    /// already under way is not restarted (false then).
    pub fn request(&self, scale: u32) -> bool {
        let Ok(mut s) = self.0.lock() else {
            return false;
        };
        match *s {
            State::Idle | State::Done(_) => {
                *s = State::Requested {
                    scale: scale.max(1),
                };
                true
            }
            State::Requested { .. } | State::Pending(_) => false,
        }
    }

    /// The finished picture (or its error), once; `None` while there is none.
    pub fn take(&self) -> Option<Result<Image, String>> {
        let mut s = self.0.lock().ok()?;
        match std::mem::take(&mut *s) {
            State::Done(r) => Some(r),
            other => {
                *s = other;
                None
            }
        }
    }

    /// A capture is asked for or under way (the view keeps repainting until it is done).
    pub fn busy(&self) -> bool {
        matches!(
            self.0.lock().as_deref(),
            Ok(State::Requested { .. } | State::Pending(_))
        )
    }
}

/// The readback's mapping result, if the callback has run.
pub(super) fn mapping_result(r: &Readback) -> Option<Result<(), String>> {
    r.mapped.lock().ok().and_then(|m| m.clone())
}

/// Copy the mapped buffer into an [`Image`] and unmap it.
pub(super) fn finish(r: &Readback) -> Result<Image, String> {
    let image = {
        let view = r
            .buffer
            .slice(..)
            .get_mapped_range()
            .map_err(|e| format!("3D view picture: the read-back buffer is not mapped: {e}"))?;
        unpad_rows(&view, r.width, r.height, r.padded_bytes_per_row, r.bgra)
    };
    r.buffer.unmap();
    image
}

/// Tightly packed opaque RGBA from rows `padded` bytes apart (RGBA or BGRA texels).
pub fn unpad_rows(
    data: &[u8],
    width: u32,
    height: u32,
    padded: u32,
    bgra: bool,
) -> Result<Image, String> {
    let row = width as usize * 4;
    let need = (height as usize).saturating_sub(1) * padded as usize + row;
    if height == 0 || width == 0 || data.len() < need || (padded as usize) < row {
        return Err(format!(
            "3D view picture: {} bytes read back for {width} × {height} px",
            data.len()
        ));
    }
    let mut rgba = Vec::with_capacity(row * height as usize);
    for y in 0..height as usize {
        let start = y * padded as usize;
        for px in data[start..start + row].chunks_exact(4) {
            let (r, b) = if bgra { (px[2], px[0]) } else { (px[0], px[2]) };
            // The view is drawn over an opaque background; alpha carries only blending residue.
            rgba.extend_from_slice(&[r, px[1], b, 255]);
        }
    }
    Ok(Image {
        width,
        height,
        rgba,
    })
}

/// Bytes per row of a `width`-texel RGBA8 copy, rounded up to wgpu's copy alignment.
pub(super) fn padded_bytes_per_row(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * 4).div_ceil(align) * align
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padded_rows_are_stripped_and_bgra_is_swapped() {
        // A 2 × 2 BGRA picture in rows of 256 bytes comes back as 16 bytes of opaque RGBA.
        let padded = padded_bytes_per_row(2);
        assert_eq!(padded, 256);
        let mut data = vec![0u8; padded as usize * 2];
        data[..8].copy_from_slice(&[1, 2, 3, 9, 4, 5, 6, 9]);
        data[256..264].copy_from_slice(&[7, 8, 9, 9, 10, 11, 12, 9]);
        let img = unpad_rows(&data, 2, 2, padded, true).expect("image");
        assert_eq!(
            img.rgba,
            [3, 2, 1, 255, 6, 5, 4, 255, 9, 8, 7, 255, 12, 11, 10, 255]
        );
        assert!(unpad_rows(&data[..300], 2, 2, padded, false).is_ok());
        assert!(unpad_rows(&data[..200], 2, 2, padded, false).is_err());
    }

    #[test]
    fn a_second_request_waits_for_the_first() {
        // Requests do not pile up: one capture at a time, and a taken result frees the slot.
        let c = Capture::default();
        assert!(c.request(2));
        assert!(!c.request(2));
        assert!(c.busy() && c.take().is_none());
        if let Ok(mut s) = c.0.lock() {
            *s = State::Done(Err("x".into()));
        }
        assert_eq!(c.take(), Some(Err("x".into())));
        assert!(!c.busy() && c.request(1));
    }
}
