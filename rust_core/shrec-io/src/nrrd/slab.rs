//! A NRRD volume read a few z layers at a time, so that blocked extraction
//! can work on volumes larger than memory.
//!
//! The slab reader opens the files that [`read_scalar_volume`] and
//! [`read_gradient_volume`] open, through the same header parsing, checks and
//! sample conversion, so its layers hold the values those readers return, bit
//! for bit. What differs is when damaged data come to light: the header, the
//! geometry, the data file, the line skip and the length of raw and hex data
//! are checked by [`NrrdSlabReader::open`], but what only decoding reveals (a
//! short or corrupt gzip stream, a bad hex digit or ascii value) is found when
//! the layers holding it are read. Reading the last layer of a gzip file also
//! checks the stream's checksum, as the whole-file reader does.
//!
//! Raw data are read by seeking to the layers. Other encodings are decoded as
//! a stream from the start of the data: reading on continues the stream and
//! reading layers before its position starts it again, so a volume read
//! forwards is decoded once. A volume with a negative z step lies backwards in
//! the file, so reading such a compressed volume forwards restarts the stream
//! for every read.
//!
//! [`read_scalar_volume`]: super::read_scalar_volume
//! [`read_gradient_volume`]: super::read_gradient_volume

use std::fmt;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use flate2::read::MultiGzDecoder;
use shrec::Grid;

use super::decode;
use super::header::{self, DataEncoding, DataSource, Endian, Geometry};
use super::{base_dir_of, gradient_layout, scalar_layout, NrrdError, ScalarType};

/// Bytes decoded or read per step: bounds the buffers besides the output, and
/// a multiple of every sample size so that steps end on whole samples.
const CHUNK: usize = 1 << 20;

/// Output reserved ahead of decoding, in samples: a stream's length is only
/// known once decoded, and a header must not make the reader reserve memory
/// for data that are not there.
const STREAM_RESERVE: usize = 1 << 24;

/// A 3D NRRD volume (scalar, or 3-component gradient) read a few z layers at
/// a time.
pub struct NrrdSlabReader {
    grid: Grid,
    geometry: Geometry,
    scalar_type: ScalarType,
    endian: Endian,
    components: usize,
    key_values: Vec<(String, String)>,
    data: DataFile,
    /// Stream units (bytes, or values for ascii data) per file layer.
    layer_units: u64,
    access: Access,
}

/// The file that holds the samples, and what to call it in messages.
struct DataFile {
    file: File,
    path: PathBuf,
    /// The header's name for a detached data file; `None` for attached data.
    name: Option<String>,
}

impl DataFile {
    fn error(&self, source: io::Error) -> NrrdError {
        match &self.name {
            Some(name) => decode::data_file_error(name, &self.path, source),
            None => NrrdError::Read {
                path: self.path.clone(),
                source,
            },
        }
    }
}

enum Access {
    /// Raw samples, the first at this offset of the data file.
    Raw {
        first_sample: u64,
    },
    Stream(Stream),
}

/// A decoded stream and how far it has been read.
struct Stream {
    encoding: DataEncoding,
    /// Where the data start in the data file (after the line skip).
    data_start: u64,
    /// Stream units before the first sample: the byte skip of gzip and hex
    /// data, which counts decoded bytes. Ascii data skip their bytes of text
    /// before the values, inside the decoder.
    lead: u64,
    /// The byte skip of ascii data.
    text_skip: u64,
    /// `None` before the first read and after a failed one, whose stream is
    /// in no state to go on from.
    decoder: Option<Decoder>,
    /// Units read from the start of the stream.
    pos: u64,
    /// How often the stream was started, which shows whether reads go forwards.
    starts: usize,
}

enum Decoder {
    Gzip(Box<MultiGzDecoder<BufReader<File>>>),
    Hex(HexDecoder),
    Ascii(AsciiDecoder),
}

impl NrrdSlabReader {
    /// Parses the header (attached or detached data file, same rules as
    /// read_scalar_volume / read_gradient_volume) and opens the data for
    /// reading.
    ///
    /// Only the header is read into memory; the data file is measured, and
    /// the line skip read past, so that a file the whole-file readers would
    /// reject for that fails here rather than layers later.
    pub fn open(path: &Path) -> Result<Self, NrrdError> {
        let read_error = |source| NrrdError::Read {
            path: path.to_path_buf(),
            source,
        };
        let mut file = File::open(path).map_err(read_error)?;
        let head = read_header(&mut file, path)?;
        let header = header::parse(&head)?;
        let (components, (geometry, grid)) = match header.dimension {
            3 => (1, scalar_layout(&header)?),
            4 => (3, gradient_layout(&header)?),
            d => {
                return Err(NrrdError::Header(format!(
                    "dimension is {d}, expected 3 for a scalar volume \
                     or 4 for a gradient volume (sizes 3 X Y Z)"
                )))
            }
        };

        let (mut data, data_offset) = match &header.source {
            DataSource::Attached(offset) => {
                let data = DataFile {
                    file,
                    path: path.to_path_buf(),
                    name: None,
                };
                (data, *offset as u64)
            }
            DataSource::Detached(name) => {
                let data_path = decode::data_file_path(name, Some(base_dir_of(path)))?;
                let file = File::open(&data_path)
                    .map_err(|e| decode::data_file_error(name, &data_path, e))?;
                let data = DataFile {
                    file,
                    path: data_path,
                    name: Some(name.clone()),
                };
                (data, 0)
            }
        };
        let file_len = data.file.metadata().map_err(|e| data.error(e))?.len();
        let data_start = skip_lines(&mut data, data_offset, header.line_skip)?;
        let data_len = file_len.saturating_sub(data_start);

        let [nx, ny, _] = grid.dims();
        let layer_samples = (nx * ny * components) as u64;
        let skip = decode::byte_skip(&header) as u64;
        let stream = |encoding, lead, text_skip| {
            Access::Stream(Stream {
                encoding,
                data_start,
                lead,
                text_skip,
                decoder: None,
                pos: 0,
                starts: 0,
            })
        };
        let (access, unit_bytes) = match header.encoding {
            DataEncoding::Raw => {
                let first_sample = data_start + decode::raw_start(&header, data_len)?;
                (
                    Access::Raw { first_sample },
                    header.scalar_type.size_bytes(),
                )
            }
            DataEncoding::Gzip => (
                stream(DataEncoding::Gzip, skip, 0),
                header.scalar_type.size_bytes(),
            ),
            DataEncoding::Hex => {
                let total = decode::byte_skip(&header).saturating_add(header.num_bytes);
                decode::check_hex_length(data_len, total)?;
                (
                    stream(DataEncoding::Hex, skip, 0),
                    header.scalar_type.size_bytes(),
                )
            }
            DataEncoding::Ascii => (stream(DataEncoding::Ascii, 0, skip), 1),
        };
        Ok(Self {
            grid,
            geometry,
            scalar_type: header.scalar_type,
            endian: header.endian,
            components,
            key_values: header.key_values,
            data,
            layer_units: layer_samples * unit_bytes as u64,
            access,
        })
    }

    /// Vertex dims x, y, z (spatial axes; for gradient files the 3-component
    /// axis excluded).
    pub fn dims(&self) -> [usize; 3] {
        self.grid.dims()
    }

    /// Positive spacings: axes with a negative step are mirrored, as in
    /// read_scalar_volume.
    pub fn spacing(&self) -> [f64; 3] {
        self.grid.spacing()
    }

    pub fn origin(&self) -> [f64; 3] {
        self.grid.origin()
    }

    /// Whether layers can be read in any order at no extra cost (raw
    /// data, read by seeking); a compressed or text stream read backward
    /// starts again from its beginning.
    pub fn seeks(&self) -> bool {
        matches!(self.access, Access::Raw { .. })
    }

    /// The grid of the whole volume, for setting up blocks.
    pub fn grid(&self) -> Grid {
        self.grid
    }

    pub fn scalar_type(&self) -> ScalarType {
        self.scalar_type
    }

    /// 1 for scalars, 3 for gradient files.
    pub fn components(&self) -> usize {
        self.components
    }

    /// The `key:=value` pairs in file order, as the whole-file readers return
    /// them (shrec keeps settings such as the isovalue there).
    pub fn key_values(&self) -> &[(String, String)] {
        &self.key_values
    }

    /// Vertex layers z0..z1 (z1 exclusive) as f32, x fastest then y then z,
    /// converted exactly as read_scalar_volume converts (bit-identical values
    /// to the corresponding slice of read_scalar_volume(path)'s values).
    pub fn read_scalar_layers(&mut self, z0: usize, z1: usize) -> Result<Vec<f32>, NrrdError> {
        if self.components != 1 {
            return Err(NrrdError::WrongVolumeKind {
                requested: "scalar",
                found: "gradient",
            });
        }
        self.check_range(z0, z1)?;
        let (f0, f1) = self.geometry.file_layers(z0, z1);
        let samples = self.read_file_layers(f0, f1, z0, z1)?;
        Ok(self.geometry.unflip(samples))
    }

    /// The same for a gradient file: layers as [f32; 3] per vertex, identical
    /// to the corresponding slice of read_gradient_volume's values.
    pub fn read_gradient_layers(
        &mut self,
        z0: usize,
        z1: usize,
    ) -> Result<Vec<[f32; 3]>, NrrdError> {
        if self.components != 3 {
            return Err(NrrdError::WrongVolumeKind {
                requested: "gradient",
                found: "scalar",
            });
        }
        self.check_range(z0, z1)?;
        // Gradient volumes have no mirrored axes (the header checks refuse
        // them), so grid layers are file layers.
        let samples = self.read_file_layers(z0, z1, z0, z1)?;
        Ok(samples
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect())
    }

    fn check_range(&self, z0: usize, z1: usize) -> Result<(), NrrdError> {
        let layers = self.grid.dims()[2];
        if z0 >= z1 || z1 > layers {
            return Err(NrrdError::LayerRange { z0, z1, layers });
        }
        Ok(())
    }

    /// The samples of file layers `f0..f1` in file order; `z0..z1` are the
    /// grid layers asked for, for messages.
    fn read_file_layers(
        &mut self,
        f0: usize,
        f1: usize,
        z0: usize,
        z1: usize,
    ) -> Result<Vec<f32>, NrrdError> {
        let span = Span {
            start: f0 as u64 * self.layer_units,
            end: f1 as u64 * self.layer_units,
            total: self.grid.dims()[2] as u64 * self.layer_units,
            z0,
            z1,
        };
        let (ty, endian) = (self.scalar_type, self.endian);
        match &mut self.access {
            Access::Raw { first_sample } => {
                read_raw(&mut self.data, *first_sample, span, ty, endian)
            }
            Access::Stream(stream) => {
                let result = stream.read(&self.data, span, ty, endian);
                if result.is_err() {
                    stream.decoder = None;
                }
                result
            }
        }
    }
}

impl fmt::Debug for NrrdSlabReader {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (encoding, position) = match &self.access {
            Access::Raw { .. } => ("raw", None),
            Access::Stream(s) => (
                match s.encoding {
                    DataEncoding::Gzip => "gzip",
                    DataEncoding::Hex => "hex",
                    _ => "ascii",
                },
                Some((s.pos, s.starts)),
            ),
        };
        f.debug_struct("NrrdSlabReader")
            .field("data_file", &self.data.path)
            .field("grid", &self.grid)
            .field("scalar_type", &self.scalar_type)
            .field("components", &self.components)
            .field("encoding", &encoding)
            // Units decoded so far and how often the stream was started:
            // frequent restarts mean the layers are read out of order.
            .field("stream_position_and_starts", &position)
            .finish_non_exhaustive()
    }
}

/// The stream units (from the first sample) that a read covers.
#[derive(Clone, Copy)]
struct Span {
    start: u64,
    end: u64,
    /// Units in the whole volume.
    total: u64,
    z0: usize,
    z1: usize,
}

impl Span {
    fn truncated(self, encoding: DataEncoding, found: u64) -> NrrdError {
        let (data, unit) = match encoding {
            DataEncoding::Raw => ("raw data", "bytes"),
            DataEncoding::Gzip => ("gzip-decompressed data", "bytes"),
            DataEncoding::Hex => ("hex data", "bytes"),
            DataEncoding::Ascii => ("ascii data", "values"),
        };
        NrrdError::LayersTruncated {
            data,
            unit,
            z0: self.z0,
            z1: self.z1,
            expected: self.end,
            found,
        }
    }

    /// The span's length, which fits in memory: it is part of a volume whose
    /// byte size the header checked against `isize::MAX`.
    fn len(self) -> usize {
        (self.end - self.start) as usize
    }
}

fn read_raw(
    data: &mut DataFile,
    first_sample: u64,
    span: Span,
    ty: ScalarType,
    endian: Endian,
) -> Result<Vec<f32>, NrrdError> {
    data.file
        .seek(SeekFrom::Start(first_sample + span.start))
        .map_err(|e| data.error(e))?;
    let need = span.len();
    // `open` saw the file hold every sample, so the output can be reserved.
    let mut out = Vec::with_capacity(need / ty.size_bytes());
    let mut buf = vec![0; need.min(CHUNK)];
    let mut done = 0;
    while done < need {
        let step = (need - done).min(CHUNK);
        let got = read_full(&mut data.file, &mut buf[..step]).map_err(|e| data.error(e))?;
        if got < step {
            // The file shrank since it was opened.
            let found = span.start + (done + got) as u64;
            return Err(span.truncated(DataEncoding::Raw, found));
        }
        decode::convert_into(&buf[..step], ty, endian, &mut out);
        done += step;
    }
    Ok(out)
}

/// Fills `buf` from `r`, stopping short only at the end of the input.
fn read_full(r: &mut impl Read, buf: &mut [u8]) -> io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match r.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(filled)
}

impl Stream {
    fn read(
        &mut self,
        data: &DataFile,
        span: Span,
        ty: ScalarType,
        endian: Endian,
    ) -> Result<Vec<f32>, NrrdError> {
        // A position beyond u64 cannot be reached; saturating keeps it
        // unreachable instead of wrapping onto real data.
        let start = self.lead.saturating_add(span.start);
        let decoder = match self.decoder.take() {
            Some(d) if self.pos <= start => d,
            _ => self.start(data)?,
        };
        let decoder = self.decoder.insert(decoder);
        let truncated = |pos: u64| span.truncated(self.encoding, pos.saturating_sub(self.lead));

        // Decode up to the first wanted unit; what is passed over is checked
        // as the whole-file reader checks it.
        let mut scratch_bytes = Vec::new();
        let mut scratch_values = Vec::new();
        while self.pos < start {
            let step = (start - self.pos).min(CHUNK as u64) as usize;
            let got = match &mut *decoder {
                Decoder::Ascii(a) => {
                    scratch_values.clear();
                    a.read_values(step, &mut scratch_values, data)?;
                    scratch_values.len()
                }
                other => {
                    scratch_bytes.resize(step, 0);
                    other.read_bytes(&mut scratch_bytes, data)?
                }
            };
            self.pos += got as u64;
            if got < step {
                return Err(truncated(self.pos));
            }
        }

        let need = span.len();
        let samples = match self.encoding {
            DataEncoding::Ascii => need,
            _ => need / ty.size_bytes(),
        };
        let mut out = Vec::with_capacity(samples.min(STREAM_RESERVE));
        let mut done = 0;
        while done < need {
            let step = (need - done).min(CHUNK);
            let got = match &mut *decoder {
                Decoder::Ascii(a) => {
                    let before = out.len();
                    a.read_values(step, &mut out, data)?;
                    out.len() - before
                }
                other => {
                    scratch_bytes.resize(step, 0);
                    let got = other.read_bytes(&mut scratch_bytes, data)?;
                    if got == step {
                        decode::convert_into(&scratch_bytes, ty, endian, &mut out);
                    }
                    got
                }
            };
            self.pos += got as u64;
            done += got;
            if got < step {
                return Err(truncated(self.pos));
            }
        }
        if span.end == span.total {
            self.pos += decoder.check_end()?;
        }
        Ok(out)
    }

    /// A decoder at the start of the data. The previous one, if any, must be
    /// dropped first: they share the file position.
    fn start(&mut self, data: &DataFile) -> Result<Decoder, NrrdError> {
        // The decoder owns what it reads from, so it gets a handle of its own.
        let mut file = data.file.try_clone().map_err(|e| data.error(e))?;
        file.seek(SeekFrom::Start(self.data_start))
            .map_err(|e| data.error(e))?;
        let input = BufReader::with_capacity(CHUNK / 16, file);
        let decoder = match self.encoding {
            DataEncoding::Gzip => Decoder::Gzip(Box::new(MultiGzDecoder::new(input))),
            DataEncoding::Hex => Decoder::Hex(HexDecoder {
                input,
                pos: 0,
                high: None,
            }),
            _ => Decoder::Ascii(AsciiDecoder {
                input,
                skip: self.text_skip,
                token: Vec::new(),
                index: 0,
            }),
        };
        self.pos = 0;
        self.starts += 1;
        Ok(decoder)
    }
}

impl Decoder {
    /// Fills `buf` with decoded bytes (gzip, hex), stopping short only where
    /// the data end.
    fn read_bytes(&mut self, buf: &mut [u8], data: &DataFile) -> Result<usize, NrrdError> {
        match self {
            Decoder::Gzip(gz) => {
                let mut filled = 0;
                while filled < buf.len() {
                    match gz.read(&mut buf[filled..]) {
                        Ok(0) => break,
                        Ok(n) => filled += n,
                        Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                        // A stream cut off inside the samples: reported as
                        // truncated data, as the whole-file reader does.
                        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => break,
                        Err(e) => return Err(NrrdError::Gzip(e)),
                    }
                }
                Ok(filled)
            }
            Decoder::Hex(h) => h.read_bytes(buf, data),
            // Ascii data are read as values, never as bytes.
            Decoder::Ascii(_) => Ok(0),
        }
    }

    /// After the last sample: the whole-file reader decodes one byte more so
    /// that a gzip stream of the exact size reaches its end and has its
    /// checksum checked; this does the same. Returns the units read.
    fn check_end(&mut self) -> Result<u64, NrrdError> {
        let Decoder::Gzip(gz) = self else {
            return Ok(0);
        };
        let mut byte = [0u8; 1];
        loop {
            match gz.read(&mut byte) {
                Ok(n) => return Ok(n as u64),
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(NrrdError::Gzip(e)),
            }
        }
    }
}

/// Hex text decoded on demand, with the whole-file reader's rules: blanks
/// anywhere, two digits per byte, nothing looked at beyond the last byte
/// asked for.
struct HexDecoder {
    input: BufReader<File>,
    /// Bytes of text consumed, for messages.
    pos: usize,
    /// The first digit of a byte whose second is still to come.
    high: Option<u8>,
}

impl HexDecoder {
    fn read_bytes(&mut self, buf: &mut [u8], data: &DataFile) -> Result<usize, NrrdError> {
        let mut filled = 0;
        while filled < buf.len() {
            let text = self.input.fill_buf().map_err(|e| data.error(e))?;
            if text.is_empty() {
                break;
            }
            let mut used = 0;
            for &c in text {
                if filled == buf.len() {
                    break;
                }
                used += 1;
                let at = self.pos;
                self.pos += 1;
                if c.is_ascii_whitespace() {
                    continue;
                }
                let digit = decode::hex_digit(c, at)?;
                match self.high.take() {
                    Some(h) => {
                        buf[filled] = h << 4 | digit;
                        filled += 1;
                    }
                    None => self.high = Some(digit),
                }
            }
            self.input.consume(used);
        }
        Ok(filled)
    }
}

/// Ascii values parsed on demand, with the whole-file reader's separators
/// and number syntax.
struct AsciiDecoder {
    input: BufReader<File>,
    /// Bytes of text still to skip before the first value (the byte skip).
    skip: u64,
    /// The value being gathered, which may span buffer refills.
    token: Vec<u8>,
    /// Values parsed, for messages.
    index: usize,
}

impl AsciiDecoder {
    /// Appends up to `n` values to `out`, fewer only where the data end.
    fn read_values(
        &mut self,
        n: usize,
        out: &mut Vec<f32>,
        data: &DataFile,
    ) -> Result<(), NrrdError> {
        while self.skip > 0 {
            let text = self.input.fill_buf().map_err(|e| data.error(e))?;
            if text.is_empty() {
                // A skip beyond the end leaves no text, hence no values.
                self.skip = 0;
                break;
            }
            let step = (text.len() as u64).min(self.skip) as usize;
            self.input.consume(step);
            self.skip -= step as u64;
        }
        for _ in 0..n {
            if !self.next_token(data)? {
                break;
            }
            out.push(decode::ascii_value(&self.token, self.index)?);
            self.index += 1;
        }
        Ok(())
    }

    /// Gathers the next value's text into `token`; false at the end of the
    /// data.
    fn next_token(&mut self, data: &DataFile) -> Result<bool, NrrdError> {
        self.token.clear();
        loop {
            let text = self.input.fill_buf().map_err(|e| data.error(e))?;
            if text.is_empty() {
                return Ok(!self.token.is_empty());
            }
            let mut i = 0;
            if self.token.is_empty() {
                while i < text.len() && decode::is_ascii_separator(text[i]) {
                    i += 1;
                }
            }
            let begin = i;
            while i < text.len() && !decode::is_ascii_separator(text[i]) {
                i += 1;
            }
            self.token.extend_from_slice(&text[begin..i]);
            if i < text.len() {
                // The separator ends the value; it is consumed with it.
                self.input.consume(i + 1);
                return Ok(true);
            }
            self.input.consume(i);
        }
    }
}

/// The beginning of `file` up to the end of its header: through the blank
/// line that ends an attached header, or the whole file when there is none
/// (a detached header). Reading stops there so that the data are never held
/// in memory.
fn read_header(file: &mut File, path: &Path) -> Result<Vec<u8>, NrrdError> {
    // A first line this long is no magic line; checking it then keeps a
    // large file without line ends from being read whole for nothing. The
    // message shows only the line's first 40 characters, which this many
    // bytes always hold, so it matches the whole-file reader's.
    const LONGEST_CHECKED_LINE: usize = 4096;
    let mut buf: Vec<u8> = Vec::new();
    let mut magic_checked = false;
    loop {
        let old = buf.len();
        let step = old.clamp(64 * 1024, 16 * CHUNK);
        buf.resize(old + step, 0);
        let got = loop {
            match file.read(&mut buf[old..]) {
                Ok(n) => break n,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(source) => {
                    return Err(NrrdError::Read {
                        path: path.to_path_buf(),
                        source,
                    })
                }
            }
        };
        buf.truncate(old + got);
        if !magic_checked {
            let first = match buf.iter().position(|&b| b == b'\n') {
                Some(n) => Some(buf[..n].strip_suffix(b"\r").unwrap_or(&buf[..n])),
                None if buf.len() >= LONGEST_CHECKED_LINE => Some(&buf[..]),
                None => None,
            };
            if let Some(first) = first {
                header::check_magic(first)?;
                magic_checked = true;
            }
        }
        if let Some(len) = header::attached_header_len(&buf) {
            buf.truncate(len);
            return Ok(buf);
        }
        if got == 0 {
            return Ok(buf);
        }
    }
}

/// Reads past `lines` lines from `offset` of the data file, as the
/// whole-file reader skips them, and returns where the data then start.
fn skip_lines(data: &mut DataFile, offset: u64, lines: usize) -> Result<u64, NrrdError> {
    if lines == 0 {
        return Ok(offset);
    }
    data.file
        .seek(SeekFrom::Start(offset))
        .map_err(|e| data.error(e))?;
    let mut input = BufReader::with_capacity(64 * 1024, &data.file);
    let mut pos = offset;
    for done in 0..lines {
        loop {
            let text = input.fill_buf().map_err(|e| data.error(e))?;
            if text.is_empty() {
                return Err(decode::line_skip_error(lines, done));
            }
            match text.iter().position(|&b| b == b'\n') {
                Some(n) => {
                    input.consume(n + 1);
                    pos += n as u64 + 1;
                    break;
                }
                None => {
                    let n = text.len();
                    input.consume(n);
                    pos += n as u64;
                }
            }
        }
    }
    Ok(pos)
}

/// Blocked extraction reads its scalars from a reader of a scalar file.
impl shrec::LayerSource for NrrdSlabReader {
    fn grid(&self) -> Grid {
        NrrdSlabReader::grid(self)
    }
    fn scalars(&mut self, z0: usize, z1: usize) -> Result<Vec<f32>, String> {
        self.read_scalar_layers(z0, z1).map_err(|e| e.to_string())
    }
    fn seeks(&self) -> bool {
        NrrdSlabReader::seeks(self)
    }
}

/// Blocked extraction reads exact gradients from a reader of a gradient file.
impl shrec::blocks::GradientLayerSource for NrrdSlabReader {
    fn gradients(&mut self, z0: usize, z1: usize) -> Result<Vec<[f32; 3]>, String> {
        self.read_gradient_layers(z0, z1).map_err(|e| e.to_string())
    }
    fn seeks(&self) -> bool {
        NrrdSlabReader::seeks(self)
    }
}

#[cfg(test)]
mod tests {
    use std::fs;
    use std::io::Write;
    use std::sync::atomic::{AtomicUsize, Ordering};

    use flate2::write::GzEncoder;
    use flate2::Compression;
    use shrec::Gradients;

    use super::*;
    use crate::nrrd::{
        read_gradient_volume, read_scalar_volume, write_detached, write_gradient_volume,
        write_scalar_data, Encoding, ScalarData, WriteOptions,
    };

    /// A folder under the system's temporary folder, removed when dropped.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            static COUNT: AtomicUsize = AtomicUsize::new(0);
            let n = COUNT.fetch_add(1, Ordering::Relaxed);
            let dir = std::env::temp_dir()
                .join(format!("shrec-io-slab-{}-{name}-{n}", std::process::id()));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            Self(dir)
        }

        fn path(&self, name: &str) -> PathBuf {
            self.0.join(name)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    const DIMS: [usize; 3] = [5, 4, 7];
    const LAYER: usize = DIMS[0] * DIMS[1];
    const N: usize = LAYER * DIMS[2];
    /// Forward, backward (restart), forward, backward.
    const RANGES: [(usize, usize); 4] = [(0, 7), (2, 5), (6, 7), (1, 3)];

    fn opts(encoding: Encoding) -> WriteOptions {
        WriteOptions {
            encoding,
            key_values: vec![("shrec_isovalue".into(), "0.5".into())],
        }
    }

    fn mix(i: usize) -> u64 {
        (i as u64 + 1)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .rotate_left(23)
    }

    /// Both extremes of each type, then scrambled values; 32-bit integers and
    /// doubles include values that `f32` rounds.
    fn sample_data(t: ScalarType) -> ScalarData {
        let idx = 0..N;
        match t {
            ScalarType::Int8 => ScalarData::Int8(
                idx.map(|i| {
                    [i8::MIN, i8::MAX][..]
                        .get(i)
                        .copied()
                        .unwrap_or(mix(i) as i8)
                })
                .collect(),
            ),
            ScalarType::UInt8 => ScalarData::UInt8(
                idx.map(|i| [0, u8::MAX][..].get(i).copied().unwrap_or(mix(i) as u8))
                    .collect(),
            ),
            ScalarType::Int16 => ScalarData::Int16(
                idx.map(|i| {
                    [i16::MIN, i16::MAX][..]
                        .get(i)
                        .copied()
                        .unwrap_or(mix(i) as i16)
                })
                .collect(),
            ),
            ScalarType::UInt16 => ScalarData::UInt16(
                idx.map(|i| [0, u16::MAX][..].get(i).copied().unwrap_or(mix(i) as u16))
                    .collect(),
            ),
            ScalarType::Int32 => ScalarData::Int32(
                idx.map(|i| {
                    [i32::MIN, i32::MAX][..]
                        .get(i)
                        .copied()
                        .unwrap_or(mix(i) as i32)
                })
                .collect(),
            ),
            ScalarType::UInt32 => ScalarData::UInt32(
                idx.map(|i| [0, u32::MAX][..].get(i).copied().unwrap_or(mix(i) as u32))
                    .collect(),
            ),
            ScalarType::Float => ScalarData::Float(
                idx.map(|i| {
                    let special = [f32::MIN, f32::MAX, -0.0, f32::MIN_POSITIVE / 8.0];
                    special
                        .get(i)
                        .copied()
                        .unwrap_or((mix(i) as i32) as f32 * 1.0e-4)
                })
                .collect(),
            ),
            ScalarType::Double => ScalarData::Double(
                idx.map(|i| {
                    let special = [f64::MIN, 1e300, -1e-300, 0.1];
                    special
                        .get(i)
                        .copied()
                        .unwrap_or((mix(i) as i64) as f64 * 1.0e-9)
                })
                .collect(),
            ),
        }
    }

    fn grid(with_origin: bool) -> Grid {
        let origin = if with_origin {
            [1.5, -2.0, 3.25]
        } else {
            [0.0; 3]
        };
        Grid::new(DIMS, [0.5, 1.25, 2.0], origin).unwrap()
    }

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn vector_bits(v: &[[f32; 3]]) -> Vec<[u32; 3]> {
        v.iter().map(|g| g.map(f32::to_bits)).collect()
    }

    /// Compares `ranges` (then every other range, in an order that goes back
    /// and forth) with the whole-file reader's values.
    fn check_scalar_layers(path: &Path, ranges: &[(usize, usize)]) {
        let whole = read_scalar_volume(path).unwrap();
        let mut r = NrrdSlabReader::open(path).unwrap();
        let g = whole.volume.grid();
        assert_eq!(r.dims(), g.dims());
        assert_eq!(r.spacing(), g.spacing());
        assert_eq!(r.origin(), g.origin());
        assert_eq!(r.grid(), *g);
        assert_eq!(r.scalar_type(), whole.scalar_type);
        assert_eq!(r.components(), 1);
        assert_eq!(r.key_values(), &whole.key_values[..]);
        let [nx, ny, nz] = g.dims();
        let layer = nx * ny;
        let values = whole.volume.values();
        let mut all: Vec<(usize, usize)> = ranges.to_vec();
        for z1 in (1..=nz).rev() {
            for z0 in 0..z1 {
                all.push((z0, z1));
            }
        }
        for (z0, z1) in all {
            let got = r.read_scalar_layers(z0, z1).unwrap();
            assert_eq!(
                bits(&got),
                bits(&values[z0 * layer..z1 * layer]),
                "{} layers {z0}..{z1}",
                path.display()
            );
        }
    }

    fn starts(r: &NrrdSlabReader) -> usize {
        match &r.access {
            Access::Raw { .. } => 0,
            Access::Stream(s) => s.starts,
        }
    }

    #[test]
    fn scalar_layers_match_the_whole_file_reader() {
        let dir = TempDir::new("scalar");
        for (n, &t) in ScalarType::ALL.iter().enumerate() {
            let data = sample_data(t);
            for encoding in [Encoding::Raw, Encoding::Gzip] {
                for detached in [false, true] {
                    let grid = grid(n % 2 == 1);
                    let path = if detached {
                        let p = dir.path(&format!("{t}-{encoding}.nhdr"));
                        write_detached(&p, &grid, &data, &opts(encoding)).unwrap();
                        p
                    } else {
                        let p = dir.path(&format!("{t}-{encoding}.nrrd"));
                        write_scalar_data(&p, &grid, &data, &opts(encoding)).unwrap();
                        p
                    };
                    let whole = read_scalar_volume(&path).unwrap();
                    assert_eq!(bits(whole.volume.values()), bits(&data.to_f32()));

                    let mut r = NrrdSlabReader::open(&path).unwrap();
                    assert_eq!(r.scalar_type(), t);
                    for (z0, z1) in RANGES {
                        let got = r.read_scalar_layers(z0, z1).unwrap();
                        assert_eq!(
                            bits(&got),
                            bits(&whole.volume.values()[z0 * LAYER..z1 * LAYER]),
                            "{t} {encoding} detached {detached} layers {z0}..{z1}"
                        );
                    }
                    // Raw data seek; a stream restarts only to go back.
                    let expected_starts = if encoding == Encoding::Raw { 0 } else { 3 };
                    assert_eq!(starts(&r), expected_starts, "{t} {encoding}");
                    check_scalar_layers(&path, &RANGES);
                }
            }
        }
    }

    fn gradients() -> Vec<[f32; 3]> {
        (0..N)
            .map(|i| {
                let m = mix(i);
                [
                    (m as i16) as f32 / 7.0,
                    if i == 3 {
                        -0.0
                    } else {
                        (m >> 16) as i16 as f32 * 1e-3
                    },
                    f32::from_bits(((m >> 32) as u32 & 0x807f_ffff) | 0x3f00_0000),
                ]
            })
            .collect()
    }

    /// Moves the attached data of `attached` into a data file next to a
    /// detached header, as another tool could have written the pair.
    fn detach(attached: &Path, header_name: &str, data_name: &str) -> PathBuf {
        let bytes = fs::read(attached).unwrap();
        let len = header::attached_header_len(&bytes).unwrap();
        let mut head = bytes[..len - 1].to_vec();
        head.extend_from_slice(format!("data file: {data_name}\n").as_bytes());
        let dir = attached.parent().unwrap();
        fs::write(dir.join(data_name), &bytes[len..]).unwrap();
        let header_path = dir.join(header_name);
        fs::write(&header_path, head).unwrap();
        header_path
    }

    #[test]
    fn gradient_layers_match_the_whole_file_reader() {
        let dir = TempDir::new("gradient");
        let values = gradients();
        for (n, encoding) in [Encoding::Raw, Encoding::Gzip].into_iter().enumerate() {
            let grid = grid(n == 1);
            let g = Gradients::new(&grid, values.clone()).unwrap();
            let attached = dir.path(&format!("g-{encoding}.nrrd"));
            write_gradient_volume(&attached, &grid, &g, &opts(encoding)).unwrap();
            let detached = detach(
                &attached,
                &format!("g-{encoding}.nhdr"),
                &format!("g-{encoding}.data"),
            );
            for path in [attached, detached] {
                let whole = read_gradient_volume(&path).unwrap();
                assert_eq!(vector_bits(&whole.gradients.values()), vector_bits(&values));
                let mut r = NrrdSlabReader::open(&path).unwrap();
                assert_eq!(r.dims(), DIMS);
                assert_eq!(r.spacing(), whole.grid.spacing());
                assert_eq!(r.origin(), whole.grid.origin());
                assert_eq!(r.components(), 3);
                assert_eq!(r.scalar_type(), ScalarType::Float);
                for (z0, z1) in RANGES {
                    let got = r.read_gradient_layers(z0, z1).unwrap();
                    assert_eq!(
                        vector_bits(&got),
                        vector_bits(&whole.gradients.values()[z0 * LAYER..z1 * LAYER]),
                        "{} layers {z0}..{z1}",
                        path.display()
                    );
                }
            }
        }
    }

    /// A header from field lines, ended by the blank line, then `data`.
    fn file(fields: &[&str], data: &[u8]) -> Vec<u8> {
        let mut out = b"NRRD0004\n".to_vec();
        for f in fields {
            out.extend_from_slice(f.as_bytes());
            out.push(b'\n');
        }
        out.push(b'\n');
        out.extend_from_slice(data);
        out
    }

    fn gzip(bytes: &[u8]) -> Vec<u8> {
        let mut enc = GzEncoder::new(Vec::new(), Compression::default());
        enc.write_all(bytes).unwrap();
        enc.finish().unwrap()
    }

    fn be_shorts() -> Vec<u8> {
        (0..N).flat_map(|i| (mix(i) as i16).to_be_bytes()).collect()
    }

    fn le_floats(values: &[f32]) -> Vec<u8> {
        values.iter().flat_map(|v| v.to_le_bytes()).collect()
    }

    fn noise_floats() -> Vec<f32> {
        (0..N).map(|i| (mix(i) as i32) as f32 * 1e-3).collect()
    }

    /// Encodings, skips, byte orders and mirrored axes the writer never
    /// produces, each read layer by layer exactly as the whole-file reader
    /// reads it.
    #[test]
    fn hand_built_layouts_match_the_whole_file_reader() {
        let dir = TempDir::new("layouts");
        let sizes = "sizes: 5 4 7";
        let hex: String = be_shorts()
            .chunks(7)
            .map(|c| c.iter().map(|b| format!("{b:02X}")).collect::<String>() + " \n")
            .collect();
        let ascii: String = noise_floats()
            .iter()
            .enumerate()
            .map(|(i, v)| format!("{v}{}", if i % 3 == 0 { ",\n" } else { " , " }))
            .collect();
        let mut preamble_raw = b"junk\nmore junk\nsome preamble".to_vec();
        preamble_raw.extend_from_slice(&be_shorts());
        let mut trailing_raw = b"skipped!".to_vec();
        trailing_raw.extend_from_slice(&le_floats(&noise_floats()));
        trailing_raw.extend_from_slice(b"trailing data");
        let mut skipped_gzip = b"a line\n".to_vec();
        let mut decoded = b"1234".to_vec();
        decoded.extend_from_slice(&be_shorts());
        skipped_gzip.extend_from_slice(&gzip(&decoded));
        let mirrored = "space directions: (-0.5,0,0) (0,-1,0) (0,0,-2)";

        let cases: Vec<(&str, Vec<&str>, Vec<u8>)> = vec![
            (
                "hex",
                vec![
                    "type: short",
                    "encoding: hex",
                    "endian: big",
                    "byte skip: 2",
                ],
                format!("0a0B\n{hex}zz not read").into_bytes(),
            ),
            (
                "ascii",
                vec![
                    "type: double",
                    "encoding: ascii",
                    "line skip: 1",
                    "byte skip: 3",
                ],
                format!("a line\nxyz{ascii} x not read").into_bytes(),
            ),
            (
                "raw-end",
                vec![
                    "type: short",
                    "encoding: raw",
                    "endian: big",
                    "line skip: 1",
                    "byte skip: -1",
                ],
                preamble_raw,
            ),
            (
                "raw-skip",
                vec![
                    "type: float",
                    "encoding: raw",
                    "endian: little",
                    "byte skip: 8",
                ],
                trailing_raw.clone(),
            ),
            (
                "gzip-skip",
                vec![
                    "type: short",
                    "encoding: gzip",
                    "endian: big",
                    "line skip: 1",
                    "byte skip: 4",
                ],
                skipped_gzip,
            ),
            (
                "mirrored-raw",
                vec![
                    "type: float",
                    "encoding: raw",
                    "endian: little",
                    "byte skip: 8",
                    mirrored,
                    "space origin: (1,2,3)",
                ],
                trailing_raw,
            ),
            (
                "mirrored-gzip",
                vec![
                    "type: int16",
                    "encoding: gzip",
                    "endian: big",
                    mirrored,
                    "space origin: (1,2,3)",
                ],
                gzip(&be_shorts()),
            ),
            (
                "mirrored-ascii",
                vec!["type: float", "encoding: txt", "spacings: 1 1 -3"],
                ascii.clone().into_bytes(),
            ),
        ];
        for (name, mut fields, data) in cases {
            fields.splice(0..0, ["dimension: 3", sizes]);
            let path = dir.path(&format!("{name}.nrrd"));
            fs::write(&path, file(&fields, &data)).unwrap();
            check_scalar_layers(&path, &RANGES);
        }

        // A CRLF header and a detached data file in a subfolder.
        fs::create_dir_all(dir.path("sub")).unwrap();
        fs::write(dir.path("sub/data.txt"), format!("skip\r\n{ascii}")).unwrap();
        let header = "NRRD0005\r\ntype: float\r\ndimension: 3\r\nsizes: 5 4 7\r\n\
                      encoding: ascii\r\nlineskip: 1\r\ndatafile: sub/data.txt\r\n";
        let path = dir.path("crlf.nhdr");
        fs::write(&path, header).unwrap();
        check_scalar_layers(&path, &RANGES);
    }

    #[test]
    fn readers_can_move_to_other_threads() {
        fn send<T: Send>() {}
        send::<NrrdSlabReader>();
    }

    #[test]
    fn bad_layer_ranges_and_wrong_volume_kinds() {
        let dir = TempDir::new("ranges");
        let grid = grid(false);
        let scalar = dir.path("s.nrrd");
        write_scalar_data(
            &scalar,
            &grid,
            &sample_data(ScalarType::UInt8),
            &opts(Encoding::Raw),
        )
        .unwrap();
        let gradient = dir.path("g.nrrd");
        let g = Gradients::new(&grid, gradients()).unwrap();
        write_gradient_volume(&gradient, &grid, &g, &opts(Encoding::Gzip)).unwrap();

        let mut s = NrrdSlabReader::open(&scalar).unwrap();
        let mut g = NrrdSlabReader::open(&gradient).unwrap();
        for (z0, z1) in [(5, 3), (3, 3), (3, 8), (7, 8)] {
            let want = format!("layers {z0}..{z1} requested from a volume of 7 layers");
            let e = s.read_scalar_layers(z0, z1).unwrap_err();
            assert!(
                matches!(e, NrrdError::LayerRange { layers: 7, .. }),
                "{e:?}"
            );
            assert_eq!(e.to_string(), want);
            assert_eq!(
                g.read_gradient_layers(z0, z1).unwrap_err().to_string(),
                want
            );
        }
        assert_eq!(
            g.read_scalar_layers(0, 1).unwrap_err().to_string(),
            "scalar layers requested from a gradient volume; use read_gradient_layers"
        );
        assert_eq!(
            s.read_gradient_layers(0, 1).unwrap_err().to_string(),
            "gradient layers requested from a scalar volume; use read_scalar_layers"
        );
        // Refused requests leave the readers usable.
        assert_eq!(s.read_scalar_layers(0, 7).unwrap().len(), N);
        assert_eq!(g.read_gradient_layers(6, 7).unwrap().len(), LAYER);
    }

    #[test]
    fn truncated_raw_data() {
        let dir = TempDir::new("raw-trunc");
        let fields = [
            "type: float",
            "dimension: 3",
            "sizes: 5 4 7",
            "encoding: raw",
            "endian: little",
        ];
        let data = le_floats(&noise_floats());
        // Short at open: refused with the whole-file reader's own message.
        let path = dir.path("short.nrrd");
        fs::write(&path, file(&fields, &data[..data.len() - 1])).unwrap();
        let e = NrrdSlabReader::open(&path).unwrap_err();
        assert_eq!(
            e.to_string(),
            "NRRD data: expected 560 bytes of raw data, found 559: the data are truncated"
        );
        assert_eq!(
            e.to_string(),
            read_scalar_volume(&path).unwrap_err().to_string()
        );

        // Cut after opening: 3.5 layers of 80 bytes are left.
        let path = dir.path("cut.nrrd");
        let bytes = file(&fields, &data);
        fs::write(&path, &bytes).unwrap();
        let mut r = NrrdSlabReader::open(&path).unwrap();
        let header_len = (bytes.len() - data.len()) as u64;
        fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .unwrap()
            .set_len(header_len + 280)
            .unwrap();
        let first = r.read_scalar_layers(0, 3).unwrap();
        assert_eq!(bits(&first), bits(&noise_floats()[..3 * LAYER]));
        assert_eq!(
            r.read_scalar_layers(2, 5).unwrap_err().to_string(),
            "NRRD data: the raw data end after 280 bytes, but layers 2..5 need 400: \
             the data are truncated"
        );
    }

    #[test]
    fn truncated_and_corrupt_gzip_data() {
        let dir = TempDir::new("gzip-trunc");
        let fields = [
            "type: float",
            "dimension: 3",
            "sizes: 5 4 7",
            "encoding: gzip",
            "endian: little",
        ];
        let values = noise_floats();
        let data = le_floats(&values);

        // A valid stream that holds 3.5 of the 7 layers.
        let path = dir.path("short.nrrd");
        fs::write(&path, file(&fields, &gzip(&data[..280]))).unwrap();
        assert!(read_scalar_volume(&path).is_err());
        let mut r = NrrdSlabReader::open(&path).unwrap();
        let first = r.read_scalar_layers(0, 3).unwrap();
        assert_eq!(bits(&first), bits(&values[..3 * LAYER]));
        let e = r.read_scalar_layers(2, 5).unwrap_err();
        assert!(
            matches!(
                e,
                NrrdError::LayersTruncated {
                    expected: 400,
                    found: 280,
                    ..
                }
            ),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            "NRRD data: the gzip-decompressed data end after 280 bytes, but layers 2..5 \
             need 400: the data are truncated"
        );
        // Past the end too: the whole stream is decoded to find that out.
        assert_eq!(
            r.read_scalar_layers(5, 7).unwrap_err().to_string(),
            "NRRD data: the gzip-decompressed data end after 280 bytes, but layers 5..7 \
             need 560: the data are truncated"
        );
        // A failed read leaves the reader usable.
        assert_eq!(
            bits(&r.read_scalar_layers(1, 2).unwrap()),
            bits(&values[LAYER..2 * LAYER])
        );

        // A damaged checksum: only the last layer reaches it, and fails as the
        // whole-file reader fails.
        let mut gz = gzip(&data);
        let crc = gz.len() - 8;
        gz[crc] ^= 0xff;
        let path = dir.path("crc.nrrd");
        fs::write(&path, file(&fields, &gz)).unwrap();
        let whole = read_scalar_volume(&path).unwrap_err().to_string();
        assert!(
            whole.starts_with("NRRD data: the gzip stream is corrupt: "),
            "{whole}"
        );
        let mut r = NrrdSlabReader::open(&path).unwrap();
        assert_eq!(
            bits(&r.read_scalar_layers(0, 6).unwrap()),
            bits(&values[..6 * LAYER])
        );
        assert_eq!(r.read_scalar_layers(6, 7).unwrap_err().to_string(), whole);

        // Not gzip at all.
        let path = dir.path("garbage.nrrd");
        fs::write(&path, file(&fields, b"this is not gzip at all")).unwrap();
        let mut r = NrrdSlabReader::open(&path).unwrap();
        assert_eq!(
            r.read_scalar_layers(0, 1).unwrap_err().to_string(),
            read_scalar_volume(&path).unwrap_err().to_string()
        );
    }

    #[test]
    fn bad_hex_and_ascii_data_fail_in_their_layer() {
        let dir = TempDir::new("text-errors");
        let fields = ["type: uchar", "dimension: 3", "sizes: 5 4 7"];
        let mut hex = "00".repeat(2 * LAYER) + "0g";
        hex.push_str(&"11".repeat(5 * LAYER));
        let path = dir.path("hex.nrrd");
        let mut f = fields.to_vec();
        f.push("encoding: hex");
        fs::write(&path, file(&f, hex.as_bytes())).unwrap();
        let whole = read_scalar_volume(&path).unwrap_err().to_string();
        assert_eq!(
            whole,
            "NRRD data: hex data has 'g', not a hex digit, at byte 81"
        );
        let mut r = NrrdSlabReader::open(&path).unwrap();
        assert_eq!(r.read_scalar_layers(0, 2).unwrap(), vec![0.0; 2 * LAYER]);
        assert_eq!(r.read_scalar_layers(1, 3).unwrap_err().to_string(), whole);
        // Going past the bad digit checks it too.
        assert_eq!(r.read_scalar_layers(5, 6).unwrap_err().to_string(), whole);

        // Hex text too short for the samples is refused when opened.
        let path = dir.path("hex-short.nrrd");
        fs::write(&path, file(&f, "ab".repeat(N - 1).as_bytes())).unwrap();
        assert_eq!(
            NrrdSlabReader::open(&path).unwrap_err().to_string(),
            read_scalar_volume(&path).unwrap_err().to_string()
        );

        let mut f = fields.to_vec();
        f.push("encoding: ascii");
        let text = "1 ".repeat(3 * LAYER + 4) + "one 2";
        let path = dir.path("ascii.nrrd");
        fs::write(&path, file(&f, text.as_bytes())).unwrap();
        let whole = read_scalar_volume(&path).unwrap_err().to_string();
        assert_eq!(whole, "NRRD data: ascii value 64 \"one\" is not a number");
        let mut r = NrrdSlabReader::open(&path).unwrap();
        assert_eq!(r.read_scalar_layers(1, 3).unwrap(), vec![1.0; 2 * LAYER]);
        assert_eq!(r.read_scalar_layers(3, 4).unwrap_err().to_string(), whole);

        let path = dir.path("ascii-short.nrrd");
        fs::write(&path, file(&f, "2 ".repeat(3 * LAYER + 4).as_bytes())).unwrap();
        let mut r = NrrdSlabReader::open(&path).unwrap();
        assert_eq!(
            r.read_scalar_layers(2, 4).unwrap_err().to_string(),
            "NRRD data: the ascii data end after 64 values, but layers 2..4 need 80: \
             the data are truncated"
        );
    }

    /// Header and data-file problems are refused by `open` with the message
    /// the whole-file readers give.
    #[test]
    fn open_refuses_what_the_whole_file_readers_refuse() {
        let dir = TempDir::new("refuse");
        let good = [
            "type: float",
            "dimension: 3",
            "sizes: 2 2 2",
            "encoding: raw",
        ];
        let cases: Vec<(&str, Vec<u8>)> = vec![
            ("magic", b"P3\n2 2\n".to_vec()),
            ("no-line-end", vec![b'x'; 100_000]),
            ("version", b"NRRD0009\n".to_vec()),
            ("endian", file(&good, &[0; 32])),
            ("line-skip", {
                let mut f = good.to_vec();
                f.extend(["endian: big", "line skip: 3"]);
                file(&f, b"one\ntwo\n")
            }),
            ("missing-data-file", {
                let mut f = good.to_vec();
                f.extend(["endian: big", "data file: nowhere.raw"]);
                file(&f, b"")
            }),
            ("data-file-is-a-folder", {
                let mut f = good.to_vec();
                f.extend(["endian: big", "data file: ."]);
                file(&f, b"")
            }),
            ("rotated", {
                let mut f = good.to_vec();
                f.extend(["endian: big", "space directions: (1,1,0) (0,1,0) (0,0,1)"]);
                file(&f, &[0; 32])
            }),
            (
                "thin",
                file(
                    &[
                        "type: float",
                        "dimension: 3",
                        "sizes: 2 1 2",
                        "encoding: ascii",
                    ],
                    b"1 2 3 4",
                ),
            ),
            (
                "gradient-mirrored",
                file(
                    &[
                        "type: float",
                        "dimension: 4",
                        "sizes: 3 2 2 2",
                        "encoding: ascii",
                        "space directions: none (-1,0,0) (0,1,0) (0,0,1)",
                    ],
                    b"",
                ),
            ),
            (
                "gradient-components",
                file(
                    &[
                        "type: float",
                        "dimension: 4",
                        "sizes: 2 2 2 2",
                        "encoding: ascii",
                    ],
                    b"",
                ),
            ),
        ];
        for (name, bytes) in cases {
            let path = dir.path(&format!("{name}.nrrd"));
            fs::write(&path, bytes).unwrap();
            let e = NrrdSlabReader::open(&path).unwrap_err().to_string();
            let whole = if name.starts_with("gradient") {
                read_gradient_volume(&path)
            } else {
                read_scalar_volume(&path).map(|_| unreachable!())
            };
            assert_eq!(e, whole.unwrap_err().to_string(), "{name}");
        }

        let path = dir.path("dimension.nrrd");
        fs::write(
            &path,
            file(
                &[
                    "type: float",
                    "dimension: 2",
                    "sizes: 2 2",
                    "encoding: ascii",
                ],
                b"1 2 3 4",
            ),
        )
        .unwrap();
        assert_eq!(
            NrrdSlabReader::open(&path).unwrap_err().to_string(),
            "NRRD header: dimension is 2, expected 3 for a scalar volume \
             or 4 for a gradient volume (sizes 3 X Y Z)"
        );
        let e = NrrdSlabReader::open(&dir.path("absent.nrrd")).unwrap_err();
        assert!(matches!(e, NrrdError::Read { .. }), "{e:?}");
    }

    /// Every prefix and many byte changes of small files: errors, never
    /// panics.
    #[test]
    fn never_panics_on_damaged_files() {
        let dir = TempDir::new("damaged");
        let values: Vec<f32> = (0..24).map(|i| i as f32).collect();
        let files = [
            file(
                &[
                    "type: float",
                    "dimension: 4",
                    "sizes: 3 2 2 2",
                    "space directions: none (2,0,0) (0,2,0) (0,0,2)",
                    "space origin: (1,1,1)",
                    "encoding: raw",
                    "endian: little",
                ],
                &le_floats(&values),
            ),
            file(
                &[
                    "type: short",
                    "dimension: 3",
                    "sizes: 2 3 2",
                    "encoding: gzip",
                    "endian: big",
                    "byte skip: 2",
                ],
                &gzip(&[1u8; 26]),
            ),
            file(
                &[
                    "type: int",
                    "dimension: 3",
                    "sizes: 2 2 2",
                    "encoding: ascii",
                    "line skip: 1",
                ],
                b"skip me\n1 2 3 4 5 6 7 8\n",
            ),
            file(
                &[
                    "type: uchar",
                    "dimension: 3",
                    "sizes: 2 2 3",
                    "encoding: hex",
                ],
                b"00 01 02 03\n04 05 06 07 08 09 0a 0b\n",
            ),
        ];
        let path = dir.path("damaged.nrrd");
        let exercise = |bytes: &[u8]| {
            fs::write(&path, bytes).unwrap();
            if let Ok(mut r) = NrrdSlabReader::open(&path) {
                let nz = r.dims()[2];
                for (z0, z1) in [(0, nz), (1, nz), (0, 1), (nz - 1, nz), (2, 1), (0, nz + 1)] {
                    let _ = r.read_scalar_layers(z0, z1);
                    let _ = r.read_gradient_layers(z0, z1);
                }
            }
        };
        let mut state = 99u64;
        let mut rand = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 33) as usize
        };
        for f in &files {
            for cut in 0..=f.len() {
                exercise(&f[..cut]);
            }
            for _ in 0..300 {
                let mut g = f.clone();
                for _ in 0..1 + rand() % 4 {
                    let at = rand() % g.len();
                    g[at] = match rand() % 4 {
                        0 => b'\n',
                        1 => b'-',
                        2 => b'0' + (rand() % 10) as u8,
                        _ => rand() as u8,
                    };
                }
                exercise(&g);
            }
        }
    }
}
