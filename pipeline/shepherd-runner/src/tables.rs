//! Parquet tables through polars: written deterministically (one thread, fixed
//! compression, no timestamps), so equal data gives equal bytes; read back for ranking.

use polars::prelude::*;
use std::path::Path;

/// Writes `df` as Parquet to `out`, through a buffer (the writer's many small writes were
/// one system call each, the largest share of a cheap cell's time).
pub fn write_parquet(out: &mut std::fs::File, df: &mut DataFrame) -> anyhow::Result<()> {
    use std::io::Write;
    let mut buffered = std::io::BufWriter::new(out);
    ParquetWriter::new(&mut buffered)
        .with_compression(ParquetCompression::Zstd(None))
        .set_parallel(false)
        .finish(df)?;
    buffered.flush()?;
    Ok(())
}

/// Reads a Parquet file. polars' Parquet decoder panics on some damaged footers (polars-
/// parquet 0.55's metadata reader `expect`s a thrift field to be there; found by
/// tests/readers_fuzz.rs), so a panic in the decoder is caught here and returned as an
/// error naming the file, like every other damage.
pub fn read_parquet(path: &Path) -> anyhow::Result<DataFrame> {
    let file = std::fs::File::open(path)
        .map_err(|e| anyhow::anyhow!("cannot open {}: {e}", path.display()))?;
    let decoded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        ParquetReader::new(file).finish()
    }));
    match decoded {
        Ok(frame) => frame.map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display())),
        Err(panic) => {
            let why = (panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(anyhow::anyhow!(
                "cannot read {}: a damaged Parquet file (the decoder stopped: {why})",
                path.display()
            ))
        }
    }
}

/// The mean of a numeric or boolean column (booleans as 0/1); NaN for an empty table.
pub fn column_mean(path: &Path, column: &str) -> anyhow::Result<f64> {
    let df = read_parquet(path)?;
    let col = df
        .column(column)
        .map_err(|_| anyhow::anyhow!("{} has no column {column:?}", path.display()))?;
    let values = col.cast(&DataType::Float64)?;
    Ok(values.f64()?.mean().unwrap_or(f64::NAN))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_frame_same_bytes_and_means_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str| {
            let mut df =
                df!("success" => [true, false, true, true], "steps" => [10u32, 20, 30, 40])
                    .unwrap();
            let path = dir.path().join(name);
            write_parquet(&mut std::fs::File::create(&path).unwrap(), &mut df).unwrap();
            std::fs::read(path).unwrap()
        };
        assert_eq!(write("a.parquet"), write("b.parquet"));
        let p = dir.path().join("a.parquet");
        assert_eq!(column_mean(&p, "success").unwrap(), 0.75);
        assert_eq!(column_mean(&p, "steps").unwrap(), 25.0);
        assert!(column_mean(&p, "nope").is_err());
    }
}
