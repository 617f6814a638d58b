//! The observation a learned policy was trained on, built from LIBERO's observation keys: which
//! cameras under which request keys, their size and padding, the 180° rotation, the proprio
//! layout, the prompt, and fixed extra fields.
//!
//! The defaults ([`ObsMapping::openpi_libero`]) are those of openpi's LIBERO example, which
//! LIBERO- and RoboCerebra-trained π0 / π0-FAST checkpoints expect: `observation/image` and
//! `observation/wrist_image` (uint8 `224×224×3`, the raw LIBERO frames rotated 180° and
//! resized with padding), `observation/state` (float64 `[8]`: eef position, the axis-angle of the
//! eef quaternion, the two gripper finger positions) and `prompt`. [`ObsMapping::openvla`] is
//! OpenVLA's REST deploy: one `image` and the `instruction`.

use std::collections::BTreeMap;

use cerebra_env::GymObservation;
use serde::{Deserialize, Serialize};

use crate::wire::{Field, NdArray, Request};

/// One camera image of the request.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraKey {
    /// The request key (`observation/image`).
    pub key: String,
    /// The camera (`agentview`, `robot0_eye_in_hand`); its LIBERO observation key is
    /// `<camera>_image`.
    pub camera: String,
}

/// How a frame is brought to the policy's size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Resize {
    /// openpi's `resize_with_pad`: keep the aspect ratio (PIL bilinear, antialiased), pad with
    /// black to the square.
    #[default]
    Pad,
    /// Stretch to the square (PIL bilinear, antialiased).
    Stretch,
}

/// The proprio vector.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StateLayout {
    /// openpi's LIBERO layout, 8-D: `robot0_eef_pos` (3), the axis-angle of `robot0_eef_quat`
    /// (xyzw, robosuite's `quat2axisangle`) (3), `robot0_gripper_qpos` (2).
    #[default]
    Libero8,
    /// The named LIBERO vector keys, concatenated.
    Keys(Vec<String>),
}

/// Everything that decides the request a policy receives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObsMapping {
    /// Images sent. Default: agentview as `observation/image`, the wrist camera as
    /// `observation/wrist_image`.
    pub images: Vec<CameraKey>,
    /// Side of the square images sent; 0 sends them as rendered. Default 224.
    pub image_size: usize,
    /// Padding or stretching. Default: pad (a no-op for square frames).
    pub resize: Resize,
    /// Rotate the raw LIBERO frames (bottom row first, as robosuite renders) by 180°, as
    /// LIBERO-trained policies saw them. Default true.
    pub rotate_180: bool,
    /// The proprio key; `None` sends no state. Default `observation/state`.
    pub state_key: Option<String>,
    /// The proprio layout. Default: LIBERO's 8-D.
    pub state: StateLayout,
    /// The prompt key. Default `prompt`.
    pub prompt_key: String,
    /// The prompt text, with `{instruction}` replaced by the step's instruction (or, under the
    /// VLA-only baseline, the whole task's). Default `{instruction}`.
    pub prompt_template: String,
    /// Lower-case the prompt (OpenVLA lower-cases the instruction itself). Default false.
    pub prompt_lowercase: bool,
    /// Fixed fields added to every request (an `unnorm_key`). Default none.
    pub extra: BTreeMap<String, serde_json::Value>,
}

impl Default for ObsMapping {
    fn default() -> Self {
        ObsMapping::openpi_libero()
    }
}

impl ObsMapping {
    /// openpi's LIBERO example (`examples/libero/main.py`).
    pub fn openpi_libero() -> ObsMapping {
        ObsMapping {
            images: vec![
                CameraKey {
                    key: "observation/image".into(),
                    camera: "agentview".into(),
                },
                CameraKey {
                    key: "observation/wrist_image".into(),
                    camera: "robot0_eye_in_hand".into(),
                },
            ],
            image_size: 224,
            resize: Resize::Pad,
            rotate_180: true,
            state_key: Some("observation/state".into()),
            state: StateLayout::Libero8,
            prompt_key: "prompt".into(),
            prompt_template: "{instruction}".into(),
            prompt_lowercase: false,
            extra: BTreeMap::new(),
        }
    }

    /// OpenVLA's REST deploy (`vla-scripts/deploy.py`): `image` (agentview, 224², rotated) and
    /// `instruction`; the server builds the `In: What action should the robot take to …?` prompt.
    pub fn openvla() -> ObsMapping {
        ObsMapping {
            images: vec![CameraKey {
                key: "image".into(),
                camera: "agentview".into(),
            }],
            state_key: None,
            prompt_key: "instruction".into(),
            ..ObsMapping::openpi_libero()
        }
    }

    /// The cameras the request needs rendered.
    pub fn cameras(&self) -> Vec<String> {
        self.images.iter().map(|c| c.camera.clone()).collect()
    }

    /// The prompt for an instruction.
    pub fn prompt(&self, instruction: &str) -> String {
        let p = self.prompt_template.replace("{instruction}", instruction);
        if self.prompt_lowercase {
            p.to_lowercase()
        } else {
            p
        }
    }

    /// Builds the request from an observation.
    ///
    /// # Errors
    /// A message naming the missing camera or vector key.
    pub fn build(&self, obs: &GymObservation, instruction: &str) -> Result<Request, String> {
        let mut fields = Vec::new();
        for c in &self.images {
            let name = format!("{}_image", c.camera);
            let img = obs.images.get(&name).ok_or_else(|| {
                format!(
                    "the observation has no '{name}' (rendered: {})",
                    obs.images.keys().cloned().collect::<Vec<_>>().join(", ")
                )
            })?;
            let (mut w, mut h, mut rgb) = (img.width, img.height, img.rgb.clone());
            if rgb.len() != w * h * 3 {
                return Err(format!("'{name}' holds {} bytes for {w}×{h}×3", rgb.len()));
            }
            if self.rotate_180 {
                rotate_180(&mut rgb);
            }
            if self.image_size > 0 && (w != self.image_size || h != self.image_size) {
                rgb = match self.resize {
                    Resize::Pad => resize_with_pad(&rgb, w, h, self.image_size, self.image_size),
                    Resize::Stretch => resize(&rgb, w, h, self.image_size, self.image_size),
                };
                w = self.image_size;
                h = self.image_size;
            }
            fields.push((c.key.clone(), Field::Array(NdArray::u8(vec![h, w, 3], rgb))));
        }
        if let Some(key) = &self.state_key {
            let s = self.state_vector(obs)?;
            fields.push((key.clone(), Field::Array(NdArray::f64(&s))));
        }
        fields.push((
            self.prompt_key.clone(),
            Field::Text(self.prompt(instruction)),
        ));
        for (k, v) in &self.extra {
            fields.push((k.clone(), Field::Json(v.clone())));
        }
        Ok(Request { fields })
    }

    /// The proprio vector of an observation.
    ///
    /// # Errors
    /// A message naming the missing key.
    pub fn state_vector(&self, obs: &GymObservation) -> Result<Vec<f64>, String> {
        let get = |k: &str| {
            obs.vectors
                .get(k)
                .cloned()
                .ok_or_else(|| format!("the observation has no '{k}'"))
        };
        Ok(match &self.state {
            StateLayout::Libero8 => {
                let p = get("robot0_eef_pos")?;
                let q = get("robot0_eef_quat")?;
                let g = get("robot0_gripper_qpos")?;
                if p.len() != 3 || q.len() != 4 || g.len() != 2 {
                    return Err(format!(
                        "eef pos/quat/gripper of lengths {}/{}/{}, expected 3/4/2",
                        p.len(),
                        q.len(),
                        g.len()
                    ));
                }
                let aa = quat2axisangle([q[0], q[1], q[2], q[3]]);
                [p.as_slice(), &aa, g.as_slice()].concat()
            }
            StateLayout::Keys(keys) => {
                let mut out = Vec::new();
                for k in keys {
                    out.extend(get(k)?);
                }
                out
            }
        })
    }
}

/// robosuite's `quat2axisangle` of an xyzw quaternion: `w` clamped to [−1, 1], zero when
/// `sqrt(1 − w²)` is (close to) zero, else `xyz · 2·acos(w) / sqrt(1 − w²)`.
pub fn quat2axisangle(q: [f64; 4]) -> [f64; 3] {
    let w = q[3].clamp(-1.0, 1.0);
    let den = (1.0 - w * w).sqrt();
    if den.abs() < 1e-12 || (1.0 - w * w) <= 0.0 {
        return [0.0; 3];
    }
    let s = 2.0 * w.acos() / den;
    [q[0] * s, q[1] * s, q[2] * s]
}

/// `img[::-1, ::-1]` of an RGB image: the pixel order reversed.
pub fn rotate_180(rgb: &mut [u8]) {
    let n = rgb.len() / 3;
    for i in 0..n / 2 {
        let j = n - 1 - i;
        for c in 0..3 {
            rgb.swap(i * 3 + c, j * 3 + c);
        }
    }
}

/// openpi's `resize_with_pad` of an RGB image: the largest size that fits `out_w × out_h` with
/// the aspect ratio kept (`int(side / ratio)`), resized as [`resize`] does, pasted at
/// `(int((out_w − w) / 2), int((out_h − h) / 2))` on black. A frame of the target size is returned
/// unchanged.
pub fn resize_with_pad(rgb: &[u8], w: usize, h: usize, out_w: usize, out_h: usize) -> Vec<u8> {
    if w == out_w && h == out_h {
        return rgb.to_vec();
    }
    let ratio = (w as f64 / out_w as f64).max(h as f64 / out_h as f64);
    let rw = ((w as f64 / ratio) as usize).clamp(1, out_w);
    let rh = ((h as f64 / ratio) as usize).clamp(1, out_h);
    let small = resize(rgb, w, h, rw, rh);
    let mut out = vec![0u8; out_w * out_h * 3];
    let pw = (out_w - rw) / 2;
    let ph = (out_h - rh) / 2;
    for y in 0..rh {
        let src = &small[y * rw * 3..(y + 1) * rw * 3];
        let at = ((y + ph) * out_w + pw) * 3;
        out[at..at + rw * 3].copy_from_slice(src);
    }
    out
}

/// Fixed-point precision of PIL's 8-bit resampling.
const PRECISION_BITS: u32 = 32 - 8 - 2;

/// PIL's bilinear filter weights for one axis (`precompute_coeffs`, antialiased: the support
/// grows with the downscale factor), as `(first input index, fixed-point weights)` per output.
fn coeffs(in_size: usize, out_size: usize) -> Vec<(usize, Vec<i64>)> {
    let scale = in_size as f64 / out_size as f64;
    let filterscale = scale.max(1.0);
    let support = filterscale;
    let mut out = Vec::with_capacity(out_size);
    for xx in 0..out_size {
        let center = (xx as f64 + 0.5) * scale;
        let ss = 1.0 / filterscale;
        let xmin = ((center - support + 0.5) as i64).max(0) as usize;
        let xmax = ((center + support + 0.5) as i64).min(in_size as i64) as usize;
        let mut k: Vec<f64> = (xmin..xmax)
            .map(|x| {
                let t = ((x as f64 - center + 0.5) * ss).abs();
                if t < 1.0 { 1.0 - t } else { 0.0 }
            })
            .collect();
        let ww: f64 = k.iter().sum();
        if ww != 0.0 {
            for v in &mut k {
                *v /= ww;
            }
        }
        let one = f64::from(1u32 << PRECISION_BITS);
        let fixed = k
            .iter()
            .map(|&v| {
                if v < 0.0 {
                    (-0.5 + v * one) as i64
                } else {
                    (0.5 + v * one) as i64
                }
            })
            .collect();
        out.push((xmin, fixed));
    }
    out
}

fn clip8(v: i64) -> u8 {
    (v >> PRECISION_BITS).clamp(0, 255) as u8
}

/// PIL's `Image.resize(..., BILINEAR)` of an 8-bit RGB image, bit for bit: a horizontal pass
/// into an 8-bit intermediate, then a vertical pass, each with fixed-point weights.
pub fn resize(rgb: &[u8], w: usize, h: usize, out_w: usize, out_h: usize) -> Vec<u8> {
    let half = 1i64 << (PRECISION_BITS - 1);
    let horiz = if out_w == w {
        rgb.to_vec()
    } else {
        let kx = coeffs(w, out_w);
        let mut t = vec![0u8; out_w * h * 3];
        for y in 0..h {
            for (xx, (xmin, k)) in kx.iter().enumerate() {
                for c in 0..3 {
                    let mut ss = half;
                    for (i, wgt) in k.iter().enumerate() {
                        ss += i64::from(rgb[(y * w + xmin + i) * 3 + c]) * wgt;
                    }
                    t[(y * out_w + xx) * 3 + c] = clip8(ss);
                }
            }
        }
        t
    };
    if out_h == h {
        return horiz;
    }
    let ky = coeffs(h, out_h);
    let mut out = vec![0u8; out_w * out_h * 3];
    for (yy, (ymin, k)) in ky.iter().enumerate() {
        for x in 0..out_w {
            for c in 0..3 {
                let mut ss = half;
                for (i, wgt) in k.iter().enumerate() {
                    ss += i64::from(horiz[((ymin + i) * out_w + x) * 3 + c]) * wgt;
                }
                out[(yy * out_w + x) * 3 + c] = clip8(ss);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use cerebra_env::Image;

    fn obs(w: usize, h: usize) -> GymObservation {
        let mut o = GymObservation::default();
        for cam in ["agentview", "robot0_eye_in_hand"] {
            let rgb = (0..w * h * 3).map(|i| (i % 251) as u8).collect();
            o.images.insert(
                format!("{cam}_image"),
                Image {
                    width: w,
                    height: h,
                    rgb,
                    depth: None,
                },
            );
        }
        o.vectors
            .insert("robot0_eef_pos".into(), vec![0.1, 0.2, 0.3]);
        o.vectors
            .insert("robot0_eef_quat".into(), vec![1.0, 0.0, 0.0, 0.0]);
        o.vectors
            .insert("robot0_gripper_qpos".into(), vec![0.04, -0.04]);
        o
    }

    #[test]
    fn the_openpi_request_has_libero_keys_shapes_and_dtypes() {
        let r = ObsMapping::openpi_libero()
            .build(&obs(256, 256), "pick up the bowl")
            .unwrap();
        let keys: Vec<&str> = r.fields.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(
            keys,
            [
                "observation/image",
                "observation/wrist_image",
                "observation/state",
                "prompt"
            ]
        );
        let Some(Field::Array(img)) = r.get("observation/image") else {
            panic!("image")
        };
        assert_eq!(img.shape, vec![224, 224, 3]);
        assert_eq!(img.dtype.descr(), "|u1");
        let Some(Field::Array(s)) = r.get("observation/state") else {
            panic!("state")
        };
        assert_eq!(s.dtype.descr(), "<f8");
        // A half turn about x: axis-angle (π, 0, 0).
        let v = s.to_f64();
        assert!((v[3] - std::f64::consts::PI).abs() < 1e-12, "{v:?}");
        assert_eq!(&v[6..], &[0.04, -0.04]);
        assert_eq!(
            r.get("prompt"),
            Some(&Field::Text("pick up the bowl".into()))
        );
    }

    #[test]
    fn rotation_reverses_rows_and_columns() {
        let mut px = vec![1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4];
        rotate_180(&mut px);
        assert_eq!(px, vec![4, 4, 4, 3, 3, 3, 2, 2, 2, 1, 1, 1]);
    }

    #[test]
    fn padding_keeps_the_aspect_ratio() {
        let rgb = vec![200u8; 8 * 4 * 3];
        let out = resize_with_pad(&rgb, 8, 4, 4, 4);
        // 8×4 → 4×2 pasted at row 1: rows 0 and 3 stay black.
        assert_eq!(out.len(), 4 * 4 * 3);
        assert!(out[..12].iter().all(|&v| v == 0));
        assert!(out[12..36].iter().all(|&v| v == 200));
        assert!(out[36..].iter().all(|&v| v == 0));
    }

    #[test]
    fn a_missing_camera_is_named() {
        let mut o = obs(4, 4);
        o.images.remove("robot0_eye_in_hand_image");
        let e = ObsMapping::openpi_libero().build(&o, "x").unwrap_err();
        assert!(e.contains("robot0_eye_in_hand_image"), "{e}");
    }
}
