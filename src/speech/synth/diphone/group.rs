//! Reader for Festival's grouped diphone databases (`*.group`, "EST_File index",
//! `DataFormat grouped`), as the Festvox `kal` and `ked` voices ship them.
//!
//! The layout, worked out from the files and the Edinburgh Speech Tools' file conventions:
//!
//! 1. **Index header**, ASCII lines: `EST_File index`, then `key value` lines (`DataType ascii`,
//!    `NumEntries 1619`, `IndexName kal_lpc_sep`, `DataFormat grouped`, `Version 2`,
//!    `track_file_format est_binary`, `sig_file_format snd`), ended by `EST_Header_End`.
//! 2. **Index entries**, `NumEntries` lines `name track_start wave_start middle_frame`, e.g.
//!    `uw-pau 0 3157 17`: the diphone's name (`left-right`, in the voice's own phone names,
//!    with `_`/`$` marks for cluster and syllable variants), the byte offsets of its
//!    coefficient track and of its residual signal, both counted from the first byte after
//!    the last index line, and the index of the track frame at the boundary between the two
//!    phones.
//! 3. **Per diphone, a track** in EST binary form: ASCII header `EST_File Track`,
//!    `DataType binary`, `NumFrames N`, `ByteOrder 01` (little-endian; `10` is big-endian),
//!    `NumChannels 17`, `BreaksPresent true`, `Channel_i name` lines, `EST_Header_End`, then N
//!    frames of 32-bit floats: the frame time in seconds (a pitch mark, counted from the start
//!    of the diphone's signal), a break flag when breaks are present (non-zero = a value), and
//!    the channels. In kal and ked channel 0 (`lpc_0`) is the frame's energy and channels
//!    1-16 are the predictor coefficients `a₁…a₁₆` of `s[n] = e[n] + Σ a_k s[n-k]`.
//!    Frames sit on pitch marks in voiced speech and every ~10 ms elsewhere.
//! 4. **Then its residual** `e[n]` in Sun/NeXT `snd` form: big-endian header `.snd`, header
//!    size, data size in bytes, encoding (1 = 8-bit µ-law as in kal and ked, 2 = 8-bit linear,
//!    3 = 16-bit linear), sample rate (16000), channels (1); then the samples. The signal
//!    starts one pitch period before the first frame and runs a little past the last.
//!
//! Every count, offset and size is checked: a corrupt or truncated file is a
//! [`GroupError`] naming the entry and what is wrong, never a panic.
//!
//! ```
//! use talking_head::speech::synth::diphone::group::DiphoneDb;
//! let err = DiphoneDb::parse(b"EST_File index\nNumEntries 3\n").unwrap_err();
//! assert!(err.to_string().contains("EST_Header_End"));
//! ```

use super::lpc;
use std::collections::HashMap;
use std::ops::Range;

/// What is wrong with a group file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct GroupError(pub String);

fn err<T>(msg: impl Into<String>) -> Result<T, GroupError> {
    Err(GroupError(msg.into()))
}

/// One diphone of the database: its analysis frames (pitch marks and filters) and where its
/// residual lies.
#[derive(Debug, Clone)]
pub struct Diphone {
    /// `left-right` as the database names it.
    pub name: String,
    /// Frame times (pitch marks) in seconds from the start of the diphone's signal.
    pub marks_s: Vec<f32>,
    /// Index of the frame at the boundary between the two phones.
    pub middle_frame: usize,
    /// Frame energies (channel 0).
    pub energy: Vec<f32>,
    /// Predictor coefficients, `order` per frame.
    pub predictor: Vec<f32>,
    /// Where its residual samples lie in the file, and how they are encoded.
    residual: Range<usize>,
    encoding: Encoding,
}

/// How residual samples are stored (`snd` encodings 1-3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    MuLaw,
    Linear8,
    Linear16,
}

impl Encoding {
    fn bytes_per_sample(self) -> usize {
        if self == Encoding::Linear16 {
            2
        } else {
            1
        }
    }
}

/// A diphone's residual, decoded on access (16-bit scale).
#[derive(Debug, Clone, Copy)]
pub struct Residual<'a> {
    bytes: &'a [u8],
    encoding: Encoding,
}

impl Residual<'_> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.bytes.len() / self.encoding.bytes_per_sample()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Sample `i` (16-bit scale), 0 outside the signal.
    pub fn get(&self, i: i64) -> f32 {
        if i < 0 || i as usize >= self.len() {
            return 0.0;
        }
        let i = i as usize;
        match self.encoding {
            Encoding::MuLaw => MULAW[usize::from(self.bytes[i])],
            Encoding::Linear8 => f32::from(self.bytes[i] as i8) * 256.0,
            Encoding::Linear16 => f32::from(i16::from_be_bytes([
                self.bytes[2 * i],
                self.bytes[2 * i + 1],
            ])),
        }
    }
}

/// µ-law decoding table.
static MULAW: [f32; 256] = {
    let mut t = [0.0f32; 256];
    let mut i = 0;
    while i < 256 {
        t[i] = mulaw_to_i16(i as u8) as f32;
        i += 1;
    }
    t
};

impl Diphone {
    /// The left phone's name (before the first `-`).
    pub fn left(&self) -> &str {
        self.name
            .split_once('-')
            .map_or(self.name.as_str(), |(l, _)| l)
    }

    /// The right phone's name.
    pub fn right(&self) -> &str {
        self.name.split_once('-').map_or("", |(_, r)| r)
    }

    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.marks_s.len()
    }

    /// Time of the phone boundary in seconds from the start of the signal: the middle frame's
    /// mark moved by `shift_frames` frames (fractions interpolate between marks; clamped to
    /// the first and last mark).
    pub fn boundary_s(&self, shift_frames: f32) -> f32 {
        let last = self.marks_s.len() - 1;
        let pos = (self.middle_frame as f32 + shift_frames).clamp(0.0, last as f32);
        let lo = pos.floor() as usize;
        let hi = (lo + 1).min(last);
        let f = pos - lo as f32;
        self.marks_s[lo] + f * (self.marks_s[hi] - self.marks_s[lo])
    }

    /// Time of the last frame.
    pub fn end_s(&self) -> f32 {
        self.marks_s[self.marks_s.len() - 1]
    }
}

/// A whole diphone database in memory.
#[derive(Debug, Clone)]
pub struct DiphoneDb {
    /// The index's `IndexName`.
    pub index_name: String,
    /// Samples per second of the residuals.
    pub sample_rate: u32,
    /// LPC order (predictor coefficients per frame).
    pub order: usize,
    diphones: Vec<Diphone>,
    by_name: HashMap<String, usize>,
    /// The file's bytes (residuals are decoded from them on access).
    bytes: Vec<u8>,
    /// Oddities that did not stop loading (duplicate names, clamped unstable filters, …).
    pub warnings: Vec<String>,
}

/// The most header lines or bytes a track or index header may have before it counts as
/// corrupt.
const MAX_HEADER_BYTES: usize = 1 << 16;

impl DiphoneDb {
    /// Parses a group file's bytes (copying them).
    pub fn parse(bytes: &[u8]) -> Result<DiphoneDb, GroupError> {
        Self::parse_owned(bytes.to_vec())
    }

    /// Parses a group file's bytes, keeping them.
    pub fn parse_owned(bytes: Vec<u8>) -> Result<DiphoneDb, GroupError> {
        let (mut db, residuals) = Self::parse_index(&bytes)?;
        db.bytes = bytes;
        for (d, r) in db.diphones.iter_mut().zip(residuals) {
            d.residual = r;
        }
        Ok(db)
    }

    /// Parses everything; returns the database (without its bytes) and each diphone's
    /// residual range in the file.
    fn parse_index(bytes: &[u8]) -> Result<(DiphoneDb, Vec<Range<usize>>), GroupError> {
        let (header, mut pos) = read_header(bytes, 0, "EST_File index", "the index")?;
        let entries = check_index_header(&header)?;
        let index = read_index_entries(bytes, &mut pos, entries)?;
        let data = &bytes[pos..];
        if !data.starts_with(b"EST_File Track") {
            return err("no track data after the index (file truncated or not a group file)");
        }
        let mut db = DiphoneDb {
            index_name: header.get("IndexName").cloned().unwrap_or_default(),
            sample_rate: 0,
            order: 0,
            diphones: Vec::with_capacity(index.len()),
            by_name: HashMap::with_capacity(index.len()),
            bytes: Vec::new(),
            warnings: Vec::new(),
        };
        let mut ranges = Vec::with_capacity(index.len());
        for (i, e) in index.iter().enumerate() {
            let what = format!("diphone {} `{}`", i + 1, e.name);
            // The signal runs to the next entry's track (or the end of the data).
            let wave_end = index
                .get(i + 1)
                .map_or(data.len(), |n| n.track.min(data.len()));
            let (diphone, range) = db.read_entry(data, e, wave_end, &what)?;
            // The residual's place in the whole file.
            let base = pos + e.wave;
            ranges.push(base + range.start..base + range.end);
            db.add(diphone, &what);
        }
        Ok((db, ranges))
    }

    /// One index entry's track and signal, checked against the database read so far (its
    /// LPC order and sample rate are set by the first entry); returns the diphone and its
    /// residual's range within the signal's bytes from the entry's offset.
    fn read_entry(
        &mut self,
        data: &[u8],
        e: &IndexEntry,
        wave_end: usize,
        what: &str,
    ) -> Result<(Diphone, Range<usize>), GroupError> {
        if e.wave >= data.len() {
            return err(format!(
                "{what}: its data lies past the end of the file (truncated?)"
            ));
        }
        let track = parse_track(&data[e.track..e.wave])
            .map_err(|m| GroupError(format!("{what}: track: {m}")))?;
        if track.channels < 2 {
            return err(format!(
                "{what}: track has {} channels, need energy and coefficients",
                track.channels
            ));
        }
        let order = track.channels - 1;
        if self.order == 0 {
            self.order = order;
        } else if self.order != order {
            return err(format!(
                "{what}: LPC order {order} differs from the database's {}",
                self.order
            ));
        }
        if wave_end <= e.wave {
            return err(format!("{what}: signal overlaps the next entry"));
        }
        let (rate, encoding, range) = parse_snd(&data[e.wave..wave_end])
            .map_err(|m| GroupError(format!("{what}: signal: {m}")))?;
        if self.sample_rate == 0 {
            self.sample_rate = rate;
        } else if self.sample_rate != rate {
            return err(format!(
                "{what}: sample rate {rate} differs from the database's {}",
                self.sample_rate
            ));
        }
        let n_frames = track.times.len();
        let middle = if e.middle < 0 || e.middle as usize >= n_frames {
            self.warnings.push(format!(
                "{what}: middle frame {} outside its {n_frames} frames, clamped",
                e.middle
            ));
            (e.middle.max(0) as usize).min(n_frames - 1)
        } else {
            e.middle as usize
        };
        let samples = range.len() / encoding.bytes_per_sample();
        check_frame_times(&track.times, samples as f32 / rate as f32, what)?;
        let (energy, predictor) = split_frames(&track, what)?;
        let diphone = Diphone {
            name: e.name.clone(),
            marks_s: track.times,
            middle_frame: middle,
            energy,
            predictor,
            residual: 0..0,
            encoding,
        };
        Ok((diphone, range))
    }

    /// Adds a diphone; a second one of a name stays in the list but is never looked up.
    fn add(&mut self, diphone: Diphone, what: &str) {
        if self.by_name.contains_key(&diphone.name) {
            self.warnings
                .push(format!("{what}: a second entry of that name is ignored"));
        } else {
            self.by_name
                .insert(diphone.name.clone(), self.diphones.len());
        }
        self.diphones.push(diphone);
    }

    /// The diphone of that name, if the database has it.
    pub fn get(&self, name: &str) -> Option<&Diphone> {
        self.by_name.get(name).map(|&i| &self.diphones[i])
    }

    /// Position of the diphone of that name in [`DiphoneDb::diphones`].
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// Whether the database has a diphone of that name.
    pub fn contains(&self, name: &str) -> bool {
        self.by_name.contains_key(name)
    }

    /// Every diphone, in file order.
    pub fn diphones(&self) -> &[Diphone] {
        &self.diphones
    }

    /// The residual of a diphone.
    pub fn residual(&self, d: &Diphone) -> Residual<'_> {
        Residual {
            bytes: self.bytes.get(d.residual.clone()).unwrap_or(&[]),
            encoding: d.encoding,
        }
    }

    /// The predictor coefficients of frame `frame` of a diphone.
    pub fn predictor<'a>(&self, d: &'a Diphone, frame: usize) -> &'a [f32] {
        &d.predictor[frame * self.order..(frame + 1) * self.order]
    }

    /// The reflection coefficients of frame `frame` of a diphone (an unstable frame is
    /// replaced by a nearby stable one), into `out`; returns whether it had to be stabilised.
    pub fn reflection_into(&self, d: &Diphone, frame: usize, out: &mut [f32]) -> bool {
        let (k, clamped) = lpc::predictor_to_reflection(self.predictor(d, frame));
        out.copy_from_slice(&k[..out.len()]);
        clamped
    }
}

/// Reads an EST ASCII header starting at `start`: the magic first line, then `key value`
/// lines up to `EST_Header_End`. Returns the pairs and the offset just past the end line.
fn read_header(
    bytes: &[u8],
    start: usize,
    magic: &str,
    what: &str,
) -> Result<(HashMap<String, String>, usize), GroupError> {
    let limit = (start + MAX_HEADER_BYTES).min(bytes.len());
    let region = &bytes[start..limit];
    let end_marker = b"EST_Header_End";
    let Some(end) = region
        .windows(end_marker.len())
        .position(|w| w == end_marker)
    else {
        return err(format!(
            "{what} has no EST_Header_End line (truncated or not an EST file)"
        ));
    };
    let text = std::str::from_utf8(&region[..end])
        .map_err(|_| GroupError(format!("{what}'s header is not text")))?;
    let mut lines = text.lines();
    if lines.next().map(str::trim) != Some(magic) {
        return err(format!("{what} does not start with `{magic}`"));
    }
    let mut map = HashMap::new();
    for line in lines {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let (k, v) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        map.insert(k.to_string(), v.trim().to_string());
    }
    // Skip the end line's newline.
    let mut after = end + end_marker.len();
    if region.get(after) == Some(&b'\n') {
        after += 1;
    }
    Ok((map, after))
}

struct Track {
    times: Vec<f32>,
    channels: usize,
    values: Vec<f32>,
}

fn parse_track(bytes: &[u8]) -> Result<Track, String> {
    let (h, after) = read_header(bytes, 0, "EST_File Track", "the track").map_err(|e| e.0)?;
    if h.get("DataType").map(String::as_str) != Some("binary") {
        return Err(format!(
            "DataType {:?} is not supported (only binary)",
            h.get("DataType").map_or("missing", String::as_str)
        ));
    }
    let little = match h.get("ByteOrder").map(String::as_str) {
        Some("01") | None => true,
        Some("10") => false,
        Some(o) => return Err(format!("unknown ByteOrder `{o}`")),
    };
    let int = |k: &str| -> Result<usize, String> {
        h.get(k)
            .ok_or_else(|| format!("{k} missing"))?
            .parse::<usize>()
            .map_err(|_| format!("{k} is not a number"))
    };
    let frames = int("NumFrames")?;
    let channels = int("NumChannels")?;
    if frames == 0 {
        return Err("no frames".into());
    }
    if channels > 1024 {
        return Err(format!("{channels} channels is implausible"));
    }
    let breaks = h.contains_key("BreaksPresent");
    let per_frame = 1 + usize::from(breaks) + channels;
    let need = frames
        .checked_mul(per_frame * 4)
        .ok_or_else(|| "frame count overflows".to_string())?;
    let body = &bytes[after..];
    if body.len() < need {
        return Err(format!(
            "{frames} frames of {per_frame} floats need {need} bytes, only {} present (truncated?)",
            body.len()
        ));
    }
    let float = |i: usize| -> f32 {
        let b = [
            body[4 * i],
            body[4 * i + 1],
            body[4 * i + 2],
            body[4 * i + 3],
        ];
        if little {
            f32::from_le_bytes(b)
        } else {
            f32::from_be_bytes(b)
        }
    };
    let mut times = Vec::with_capacity(frames);
    let mut values = Vec::with_capacity(frames * channels);
    for f in 0..frames {
        let base = f * per_frame;
        times.push(float(base));
        let first = base + 1 + usize::from(breaks);
        for c in 0..channels {
            values.push(float(first + c));
        }
    }
    Ok(Track {
        times,
        channels,
        values,
    })
}

/// G.711 µ-law byte to a 16-bit-scale sample.
const fn mulaw_to_i16(byte: u8) -> i16 {
    let b = !byte;
    let sign = b & 0x80;
    let exponent = (b >> 4) & 0x07;
    let mantissa = (b & 0x0f) as i32;
    let magnitude = (((mantissa << 3) + 0x84) << exponent) - 0x84;
    (if sign != 0 { -magnitude } else { magnitude }) as i16
}

/// Checks a `snd` header; returns the rate, the encoding and where the samples lie.
fn parse_snd(bytes: &[u8]) -> Result<(u32, Encoding, Range<usize>), String> {
    if bytes.len() < 24 || &bytes[..4] != b".snd" {
        return Err("no `.snd` header".into());
    }
    let word = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let offset = word(4) as usize;
    let size = word(8) as usize;
    let encoding = match word(12) {
        1 => Encoding::MuLaw,
        2 => Encoding::Linear8,
        3 => Encoding::Linear16,
        other => {
            return Err(format!(
                "sample encoding {other} is not supported (1, 2 or 3)"
            ))
        }
    };
    let rate = word(16);
    let channels = word(20);
    if offset < 24 || offset > bytes.len() {
        return Err(format!("header size {offset} is out of range"));
    }
    if channels != 1 {
        return Err(format!("{channels} channels, expected 1"));
    }
    if !(4000..=96_000).contains(&rate) {
        return Err(format!("sample rate {rate} is implausible"));
    }
    let available = bytes.len() - offset;
    let size = if size == u32::MAX as usize {
        available
    } else {
        size
    };
    if size > available {
        return Err(format!(
            "{size} bytes of samples announced, only {available} present (truncated?)"
        ));
    }
    let size = size - size % encoding.bytes_per_sample();
    Ok((rate, encoding, offset..offset + size))
}

/// One line of a group file's index.
struct IndexEntry {
    name: String,
    track: usize,
    wave: usize,
    middle: i64,
}

/// Checks the index header's formats; returns its number of entries.
fn check_index_header(header: &HashMap<String, String>) -> Result<usize, GroupError> {
    if header.get("DataFormat").map(String::as_str) != Some("grouped") {
        return err(format!(
            "the index's DataFormat is {:?}, expected `grouped` (only grouped databases are supported)",
            header.get("DataFormat").map_or("missing", String::as_str)
        ));
    }
    for (key, want) in [
        ("track_file_format", "est_binary"),
        ("sig_file_format", "snd"),
    ] {
        match header.get(key) {
            Some(v) if v == want => {}
            other => {
                return err(format!(
                    "the index's {key} is {}, only `{want}` is supported",
                    other.map_or("missing".to_string(), |v| format!("`{v}`"))
                ))
            }
        }
    }
    let entries: usize = header
        .get("NumEntries")
        .ok_or_else(|| GroupError("the index has no NumEntries".into()))?
        .parse()
        .map_err(|_| GroupError("the index's NumEntries is not a number".into()))?;
    if entries == 0 {
        return err("the index has no entries");
    }
    Ok(entries)
}

/// The index's `entries` lines from `pos` on (advanced past them).
fn read_index_entries(
    bytes: &[u8],
    pos: &mut usize,
    entries: usize,
) -> Result<Vec<IndexEntry>, GroupError> {
    let mut index = Vec::with_capacity(entries.min(100_000));
    for i in 0..entries {
        let Some(nl) = bytes[*pos..].iter().position(|&b| b == b'\n') else {
            return err(format!(
                "the index ends after {i} of {entries} entries (file truncated?)"
            ));
        };
        let line = std::str::from_utf8(&bytes[*pos..*pos + nl])
            .map_err(|_| GroupError(format!("index entry {} is not text", i + 1)))?;
        *pos += nl + 1;
        index.push(parse_index_line(line, i + 1)?);
    }
    Ok(index)
}

/// One index line: name, track offset, signal offset, middle frame (entry `n`, from 1).
fn parse_index_line(line: &str, n: usize) -> Result<IndexEntry, GroupError> {
    let fields: Vec<&str> = line.split_whitespace().collect();
    if fields.len() != 4 {
        return err(format!(
            "index entry {n} `{}` should have 4 fields (name, track offset, signal offset, middle frame)",
            line.trim()
        ));
    }
    let num = |s: &str, what: &str| -> Result<i64, GroupError> {
        s.parse::<i64>().map_err(|_| {
            GroupError(format!(
                "index entry {n} `{}`: {what} `{s}` is not a number",
                fields[0]
            ))
        })
    };
    let track = num(fields[1], "track offset")?;
    let wave = num(fields[2], "signal offset")?;
    let middle = num(fields[3], "middle frame")?;
    if track < 0 || wave <= track {
        return err(format!(
            "index entry {n} `{}`: offsets {track} and {wave} are out of order",
            fields[0]
        ));
    }
    if !fields[0].contains('-') {
        return err(format!(
            "index entry {n} `{}` is not a diphone name (left-right)",
            fields[0]
        ));
    }
    Ok(IndexEntry {
        name: fields[0].to_string(),
        track: track as usize,
        wave: wave as usize,
        middle,
    })
}

/// Frame times must rise and lie within the signal (a little slack at its end).
fn check_frame_times(times: &[f32], signal_s: f32, what: &str) -> Result<(), GroupError> {
    let mut prev = f32::NEG_INFINITY;
    for &t in times {
        if t.is_nan() || t < 0.0 || t < prev || t > signal_s + 0.05 {
            return err(format!(
                "{what}: frame time {t} s is out of order or outside its {signal_s:.3} s signal"
            ));
        }
        prev = t;
    }
    Ok(())
}

/// A track's frames split into the energy channel and the predictor coefficients.
fn split_frames(track: &Track, what: &str) -> Result<(Vec<f32>, Vec<f32>), GroupError> {
    let n_frames = track.times.len();
    let mut predictor = Vec::with_capacity(n_frames * (track.channels - 1));
    let mut energy = Vec::with_capacity(n_frames);
    for f in 0..n_frames {
        let row = &track.values[f * track.channels..(f + 1) * track.channels];
        if row.iter().any(|v| !v.is_finite()) {
            return err(format!("{what}: frame {f} holds a non-finite value"));
        }
        energy.push(row[0]);
        predictor.extend_from_slice(&row[1..]);
    }
    Ok((energy, predictor))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tiny, valid group file with the given diphones, each `frames` frames long.
    pub(crate) fn tiny_group(names: &[&str], frames: usize) -> Vec<u8> {
        let mut blobs = Vec::new();
        let mut index = String::new();
        let mut off = 0usize;
        for name in names {
            let mut track = format!(
                "EST_File Track\nDataType binary\nNumFrames {frames}\nByteOrder 01\nNumChannels 3\nBreaksPresent true\nEST_Header_End\n"
            )
            .into_bytes();
            for f in 0..frames {
                for v in [0.01 * (f + 1) as f32, 1.0, 100.0, 0.5, -0.2] {
                    track.extend_from_slice(&v.to_le_bytes());
                }
            }
            let n = (0.01 * (frames + 1) as f32 * 16000.0) as u32;
            let mut snd = b".snd".to_vec();
            for w in [24u32, n, 1, 16000, 1] {
                snd.extend_from_slice(&w.to_be_bytes());
            }
            snd.extend((0..n).map(|i| (i % 256) as u8));
            index += &format!("{name} {off} {} {}\n", off + track.len(), frames / 2);
            off += track.len() + snd.len();
            blobs.extend(track);
            blobs.extend(snd);
        }
        let mut file = format!(
            "EST_File index\nDataType ascii\nNumEntries {}\nIndexName tiny\nDataFormat grouped\nVersion 2\ntrack_file_format est_binary\nsig_file_format snd\nEST_Header_End\n",
            names.len()
        )
        .into_bytes();
        file.extend(index.into_bytes());
        file.extend(blobs);
        file
    }

    #[test]
    fn a_tiny_file_parses() {
        let db = DiphoneDb::parse(&tiny_group(&["pau-aa", "aa-pau"], 6)).expect("group file");
        assert_eq!(db.order, 2);
        assert_eq!(db.sample_rate, 16000);
        let d = db.get("aa-pau").expect("group file");
        assert_eq!((d.left(), d.right()), ("aa", "pau"));
        assert_eq!(d.frames(), 6);
        assert_eq!(d.middle_frame, 3);
        assert_eq!(db.residual(d).len(), 1120);
        assert!(db.warnings.is_empty(), "{:?}", db.warnings);
    }

    #[test]
    fn every_truncation_is_an_error_not_a_panic() {
        let file = tiny_group(&["pau-aa", "aa-pau", "pau-pau"], 5);
        for cut in (0..file.len()).step_by(7) {
            // Truncated files must fail cleanly (the last diphone's signal may shrink and
            // still be readable only if its announced size fits, which it does not).
            assert!(DiphoneDb::parse(&file[..cut]).is_err(), "cut at {cut}");
        }
    }

    #[test]
    fn corrupted_bytes_never_panic() {
        let file = tiny_group(&["pau-aa", "aa-pau"], 5);
        let mut state = 0x9e37_79b9u32;
        for _ in 0..400 {
            let mut f = file.clone();
            for _ in 0..3 {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                let i = state as usize % f.len();
                f[i] = (state >> 8) as u8;
            }
            let _ = DiphoneDb::parse(&f);
        }
    }

    #[test]
    fn errors_name_the_problem() {
        let e = DiphoneDb::parse(b"hello")
            .expect_err("group file should fail")
            .0;
        assert!(e.contains("EST_Header_End"), "{e}");
        let mut f = tiny_group(&["pau-aa"], 4);
        let text = String::from_utf8_lossy(&f).replace("NumEntries 1", "NumEntries 2");
        f = text.into_bytes();
        let e = DiphoneDb::parse(&f).expect_err("group file should fail").0;
        assert!(e.contains("entry 2") || e.contains("entries"), "{e}");
        let f = String::from_utf8_lossy(&tiny_group(&["pau-aa"], 4))
            .replace("DataFormat grouped", "DataFormat separate")
            .into_bytes();
        assert!(DiphoneDb::parse(&f)
            .expect_err("group file should fail")
            .0
            .contains("grouped"));
    }

    #[test]
    fn mulaw_decoding_matches_g711() {
        assert_eq!(mulaw_to_i16(0xff), 0);
        assert_eq!(mulaw_to_i16(0x7f), 0);
        assert_eq!(mulaw_to_i16(0x80), 32124);
        assert_eq!(mulaw_to_i16(0x00), -32124);
        assert_eq!(mulaw_to_i16(0xfe), 8);
    }
}
