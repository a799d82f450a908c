//! Height-map files: a grid of ground heights, row by row, read from a CSV table, a NumPy `.npy`
//! array or a greyscale PNG. Row `r`, column `c` is the height at the `c`-th sample along x and the
//! `r`-th along z (row 0 at the smallest z, as a map seen from above with x to the right); a 2D
//! scene's map is a single row. Every problem is reported with the file's name and, where there is
//! one, the row and column at fault.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// Samples of a height map, row-major: `values[r * columns + c]`.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightGrid {
    /// Number of rows (samples along z).
    pub rows: usize,
    /// Number of columns (samples along x).
    pub columns: usize,
    /// The samples: heights in the file's units (CSV, `.npy`) or grey levels over the largest
    /// level of the image's bit depth, in 0..=1 (PNG).
    pub values: Vec<f64>,
}

/// The format of a height-map file, from its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeightMapFormat {
    /// Comma-separated numbers, one line a row.
    Csv,
    /// A NumPy array of one or two dimensions, of floats or integers.
    Npy,
    /// A greyscale image, 1 to 16 bits.
    Png,
}

impl HeightMapFormat {
    /// The format of `path` by its extension, or an error naming the extensions read.
    pub fn of(path: &Path) -> Result<Self, String> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => Ok(Self::Csv),
            Some("npy") => Ok(Self::Npy),
            Some("png") => Ok(Self::Png),
            _ => Err(format!(
                "{}: a height map must be a .csv, .npy or .png file",
                path.display()
            )),
        }
    }
}

impl HeightGrid {
    /// Reads the height map at `path` in the format its extension names. The grid has at least
    /// two samples along each axis it spans, and every sample is a finite number.
    pub fn read(path: &Path) -> Result<Self, String> {
        let grid = match HeightMapFormat::of(path)? {
            HeightMapFormat::Csv => read_csv(path),
            HeightMapFormat::Npy => read_npy(path),
            HeightMapFormat::Png => read_png(path),
        }
        .map_err(|e| format!("{}: {e}", path.display()))?;
        grid.check()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(grid)
    }

    /// A non-empty grid of finite samples with at least two columns.
    fn check(&self) -> Result<(), String> {
        if self.rows == 0 || self.columns == 0 {
            return Err("the height map is empty".into());
        }
        if self.columns < 2 {
            return Err(format!(
                "a height map needs at least two samples along x (this one has {})",
                self.columns
            ));
        }
        if let Some(k) = self.values.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "row {}, column {} is {} (every sample must be a finite height)",
                k / self.columns + 1,
                k % self.columns + 1,
                self.values[k]
            ));
        }
        Ok(())
    }
}

/// A CSV table of numbers without a header: every line a row, every row as long as the first. An
/// empty field is a hole in the map, and is refused.
fn read_csv(path: &Path) -> Result<HeightGrid, String> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .flexible(true)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| format!("cannot read: {e}"))?;
    let mut values = Vec::new();
    let mut columns = 0;
    let mut rows = 0;
    for (r, record) in reader.records().enumerate() {
        let record = record.map_err(|e| format!("row {}: {e}", r + 1))?;
        if r == 0 {
            columns = record.len();
        } else if record.len() != columns {
            return Err(format!(
                "row {} has {} values, row 1 has {columns} (every row must be as long as the first)",
                r + 1,
                record.len()
            ));
        }
        for (c, field) in record.iter().enumerate() {
            if field.is_empty() {
                return Err(format!(
                    "row {}, column {} is empty (a hole in the map)",
                    r + 1,
                    c + 1
                ));
            }
            let v: f64 = field.parse().map_err(|_| {
                format!("row {}, column {}: `{field}` is not a number", r + 1, c + 1)
            })?;
            values.push(v);
        }
        rows += 1;
    }
    Ok(HeightGrid {
        rows,
        columns,
        values,
    })
}

/// A NumPy array of shape `(n,)` (one row) or `(rows, columns)`, in C or Fortran order, of floats
/// or integers.
fn read_npy(path: &Path) -> Result<HeightGrid, String> {
    use npyz::{DType, Order, TypeChar};
    let file = File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let npy = npyz::NpyFile::new(BufReader::new(file))
        .map_err(|e| format!("not a NumPy .npy array: {e}"))?;
    let (rows, columns) = match *npy.shape() {
        [n] => (1, n as usize),
        [r, c] => (r as usize, c as usize),
        ref s => {
            return Err(format!(
                "a height map is an array of one or two dimensions (this one has shape {s:?})"
            ));
        }
    };
    let order = npy.order();
    let values: Vec<f64> = match npy.dtype() {
        DType::Plain(t) => match (t.type_char(), t.size_field()) {
            (TypeChar::Float, 8) => npy.into_vec::<f64>(),
            (TypeChar::Float, 4) => npy
                .into_vec::<f32>()
                .map(|v| v.into_iter().map(f64::from).collect()),
            (TypeChar::Int, _) => npy
                .into_vec::<i64>()
                .map(|v| v.into_iter().map(|x| x as f64).collect()),
            (TypeChar::Uint, _) => npy
                .into_vec::<u64>()
                .map(|v| v.into_iter().map(|x| x as f64).collect()),
            _ => {
                return Err(format!(
                    "a height map holds floats or integers (this array's type is {t})"
                ));
            }
        },
        other => {
            return Err(format!(
                "a height map holds plain numbers (this array's type is {other:?})"
            ));
        }
    }
    .map_err(|e| format!("cannot read the array: {e}"))?;
    let values = match order {
        Order::C => values,
        Order::Fortran => (0..rows * columns)
            .map(|k| values[(k % columns) * rows + k / columns])
            .collect(),
    };
    Ok(HeightGrid {
        rows,
        columns,
        values,
    })
}

/// A greyscale PNG (1 to 16 bits, no alpha): each pixel's level over the largest level of its bit
/// depth, in 0..=1; the image's top row is row 0.
fn read_png(path: &Path) -> Result<HeightGrid, String> {
    let file = File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let mut decoder = png::Decoder::new(BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder
        .read_info()
        .map_err(|e| format!("not a readable PNG image: {e}"))?;
    let mut buffer = vec![
        0;
        reader
            .output_buffer_size()
            .ok_or("the image is too large to read")?
    ];
    let info = reader
        .next_frame(&mut buffer)
        .map_err(|e| format!("cannot decode the image: {e}"))?;
    if info.color_type != png::ColorType::Grayscale {
        return Err(format!(
            "a height-map image must be greyscale without alpha (this one is {:?})",
            info.color_type
        ));
    }
    let (rows, columns) = (info.height as usize, info.width as usize);
    let sixteen = info.bit_depth == png::BitDepth::Sixteen;
    let full = if sixteen { 65535.0 } else { 255.0 };
    let values = (0..rows)
        .flat_map(|r| {
            let line = &buffer[r * info.line_size..(r + 1) * info.line_size];
            (0..columns).map(move |c| {
                let level = if sixteen {
                    u16::from_be_bytes([line[2 * c], line[2 * c + 1]]) as f64
                } else {
                    line[c] as f64
                };
                level / full
            })
        })
        .collect();
    Ok(HeightGrid {
        rows,
        columns,
        values,
    })
}
