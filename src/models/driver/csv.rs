//! The small CSV files of the driver's resources (the track, the angle profile): numeric
//! rows with their line numbers, checked as they are read.

/// The numeric rows of a small CSV file, with their line numbers: `#` comments and blank
/// lines skipped, a header line before the first row allowed, fields separated by `,` or
/// `;`. Every row has N finite numbers, the first column strictly increasing (`first`:
/// its name and unit), passes `check` (which says what is wrong), and there are at least
/// two rows. Errors name the file (`what name`), the line and what was expected
/// (`columns`).
pub(super) fn numeric_rows<const N: usize>(
    what: &str,
    name: &str,
    text: &str,
    columns: &str,
    first: (&str, &str),
    check: impl Fn(&[f64; N]) -> Option<String>,
) -> Result<Vec<(usize, [f64; N])>, String> {
    let count = match N {
        2 => "two",
        3 => "three",
        _ => "all",
    };
    let mut rows: Vec<(usize, [f64; N])> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split([',', ';']).map(str::trim).collect();
        let nums: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
        let nums = match nums {
            Ok(n) => n,
            // a header line before any data
            Err(_) if rows.is_empty() && fields.iter().all(|f| f.parse::<f64>().is_err()) => {
                continue;
            }
            Err(_) => {
                return Err(format!(
                    "{what} {name}, line {}: expected {count} numbers '{columns}', found '{line}'",
                    i + 1
                ));
            }
        };
        let row: [f64; N] = match <[f64; N]>::try_from(nums) {
            Ok(r) if r.iter().all(|x| x.is_finite()) => r,
            _ => {
                return Err(format!(
                    "{what} {name}, line {}: expected {count} finite numbers '{columns}', found '{line}'",
                    i + 1
                ));
            }
        };
        if let Some((_, last)) = rows.last()
            && row[0] <= last[0]
        {
            let (label, unit) = first;
            return Err(format!(
                "{what} {name}, line {}: {label} {} {unit} is not after the previous {} {unit}",
                i + 1,
                row[0],
                last[0]
            ));
        }
        if let Some(why) = check(&row) {
            return Err(format!("{what} {name}, line {}: {why}", i + 1));
        }
        rows.push((i + 1, row));
    }
    if rows.len() < 2 {
        return Err(format!(
            "{what} {name}: needs at least two rows, found {}",
            rows.len()
        ));
    }
    Ok(rows)
}
