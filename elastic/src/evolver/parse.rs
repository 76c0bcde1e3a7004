//! Reading Surface Evolver's output: the machine-readable lines our scripts print with `printf`
//! (`TAG value …`, one line per vertex `TAG id x y z`), Evolver's own `print` of one number a line,
//! its warnings and the `Eigencounts:` line of `eigenprobe`.

use super::error::EvolverError;

/// `word` as a number; [`EvolverError::Parse`] naming `what` and the `line` when it is not one.
/// NaN and infinities pass (see [`finite_number`]).
///
/// ```
/// use elastic::evolver::parse::number;
/// assert_eq!(number("2.5e-3", "energy", "E 2.5e-3").unwrap(), 2.5e-3);
/// assert!(number("x", "energy", "E x").is_err());
/// ```
pub fn number(word: &str, what: &str, line: &str) -> Result<f64, EvolverError> {
    word.parse().map_err(|_| EvolverError::Parse {
        expected: format!("a number for {what}"),
        found: format!("`{word}` in `{line}`"),
    })
}

/// [`number`], and [`EvolverError::NonFinite`] when it is NaN or infinite.
///
/// ```
/// use elastic::evolver::{parse::finite_number, EvolverError};
/// assert_eq!(finite_number("1", "area", "A 1").unwrap(), 1.0);
/// assert!(matches!(finite_number("nan", "area", "A nan"), Err(EvolverError::NonFinite { .. })));
/// ```
pub fn finite_number(word: &str, what: &str, line: &str) -> Result<f64, EvolverError> {
    let value = number(word, what, line)?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EvolverError::NonFinite {
            what: what.to_string(),
            value,
            line: line.to_string(),
        })
    }
}

/// `word` as a number, NaN when it is not one: for tables that record a bad number as missing.
///
/// ```
/// assert!(elastic::evolver::parse::number_or_nan("-").is_nan());
/// ```
pub fn number_or_nan(word: &str) -> f64 {
    word.parse().unwrap_or(f64::NAN)
}

/// The words after `prefix` of every line that starts with the words of `prefix`, with the line.
///
/// ```
/// use elastic::evolver::parse::tagged;
/// let text = "STAGE 1e4 2.5 3\nNEWTON 1\nSTAGE 1e5 2.6 4\n";
/// let stages: Vec<Vec<&str>> = tagged(text, &["STAGE"]).map(|(w, _)| w).collect();
/// assert_eq!(stages, [["1e4", "2.5", "3"], ["1e5", "2.6", "4"]]);
/// ```
pub fn tagged<'a>(
    text: &'a str,
    prefix: &'a [&'a str],
) -> impl Iterator<Item = (Vec<&'a str>, &'a str)> + 'a {
    text.lines().filter_map(move |line| {
        let words: Vec<&str> = line.split_whitespace().collect();
        (words.len() >= prefix.len() && words[..prefix.len()] == *prefix)
            .then(|| (words[prefix.len()..].to_vec(), line))
    })
}

/// The `count` finite numbers after `prefix` on the last line that starts with `prefix` and has
/// exactly that many words after it.
///
/// ```
/// use elastic::evolver::parse::last_numbers;
/// let text = "VALUE bend 1.5\nVALUE vol 4.18879\n";
/// assert_eq!(last_numbers(text, &["VALUE", "vol"], 1).unwrap(), [4.18879]);
/// assert!(last_numbers(text, &["VALUE", "farea"], 1).is_err());
/// ```
pub fn last_numbers(text: &str, prefix: &[&str], count: usize) -> Result<Vec<f64>, EvolverError> {
    let (words, line) = tagged(text, prefix)
        .filter(|(w, _)| w.len() == count)
        .last()
        .ok_or_else(|| EvolverError::Parse {
            expected: format!("a line `{} …` with {count} numbers", prefix.join(" ")),
            found: format!("none in: {}", tail(text, 12)),
        })?;
    let what = prefix.join(" ");
    words
        .iter()
        .map(|w| finite_number(w, &what, line))
        .collect()
}

/// The rows `PREFIX id x y z` (ids from 1, as Surface Evolver numbers vertices) as one triple per
/// id, the last line of an id winning. Errors: an id that is not a number or is 0, an id of
/// `1..=max` without a line, a non-finite number.
///
/// ```
/// use elastic::evolver::parse::vertex_rows;
/// let text = "VERTEX 2 0 1 0\nVERTEX 1 1 0 0\n";
/// assert_eq!(vertex_rows(text, &["VERTEX"]).unwrap(), [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
/// assert!(vertex_rows("VERTEX 2 0 1 0\n", &["VERTEX"]).is_err()); // vertex 1 missing
/// ```
pub fn vertex_rows(text: &str, prefix: &[&str]) -> Result<Vec<[f64; 3]>, EvolverError> {
    let tag = prefix.join(" ");
    let mut rows: Vec<Option<[f64; 3]>> = Vec::new();
    for (words, line) in tagged(text, prefix) {
        let [id, x, y, z] = words.as_slice() else {
            continue;
        };
        let id = match id.parse::<usize>() {
            Ok(id) if id >= 1 => id,
            _ => {
                return Err(EvolverError::Parse {
                    expected: format!("a vertex id ≥ 1 after `{tag}`"),
                    found: format!("`{line}`"),
                })
            }
        };
        let mut p = [0.0; 3];
        for (c, w) in p.iter_mut().zip([x, y, z]) {
            *c = finite_number(w, &format!("{tag} of vertex {id}"), line)?;
        }
        if rows.len() < id {
            rows.resize(id, None);
        }
        rows[id - 1] = Some(p);
    }
    rows.iter()
        .enumerate()
        .map(|(k, p)| {
            p.ok_or_else(|| EvolverError::Parse {
                expected: format!("a `{tag}` line for vertex {}", k + 1),
                found: format!("lines for {} ids, not this one", rows.len()),
            })
        })
        .collect()
}

/// Lines holding `WARNING` or `ERROR` (Surface Evolver's warnings and recoverable errors).
///
/// ```
/// let text = "WARNING 1825: Hessian not positive definite.\nFINAL 1\nERROR 1606: Pressures invalid\n";
/// assert_eq!(elastic::evolver::parse::count_warnings(text), 2);
/// ```
pub fn count_warnings(text: &str) -> usize {
    text.lines()
        .filter(|l| l.contains("WARNING") || l.contains("ERROR"))
        .count()
}

/// The numbers of the lines that are one number each, in order: what Surface Evolver's
/// `print quantity` commands write.
///
/// ```
/// let text = "Surface Evolver 2.70\n1280\n12.566\nEnter command:\n";
/// assert_eq!(elastic::evolver::parse::bare_numbers(text), [1280.0, 12.566]);
/// ```
pub fn bare_numbers(text: &str) -> Vec<f64> {
    text.lines()
        .filter_map(|l| l.trim().parse::<f64>().ok())
        .collect()
}

/// Negative eigenvalues of the Hessian as `eigenprobe 0` prints them
/// (`Eigencounts:    N <,  Z ==,  P > `), the last such line.
///
/// ```
/// let text = "Eigencounts:    2 <,  0 ==,  1914 > \n";
/// assert_eq!(elastic::evolver::parse::negative_eigenvalues(text), Some(2));
/// ```
pub fn negative_eigenvalues(text: &str) -> Option<usize> {
    tagged(text, &["Eigencounts:"])
        .filter_map(|(w, _)| match w.as_slice() {
            [below, "<,", ..] => below.parse().ok(),
            _ => None,
        })
        .last()
}

/// The last `n` lines of `text`, joined by ` | `.
pub fn tail(text: &str, n: usize) -> String {
    let mut lines: Vec<&str> = text.lines().rev().take(n).collect();
    lines.reverse();
    lines.join(" | ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Output captured from `evolver-nox-d` 2.70a (Debian) on a refined unit cube with
    /// `star_perp_sq_mean_curvature`: two `hessian_seek`, the second with a warning (standard
    /// error merged in), then our `printf` lines, `eigenprobe 0` and two `print`s.
    const CAPTURED: &str = "Enter command: hessian_seek
  1. area:  4.93386707333851 energy:  19.8452350488726  scale: 0.499956
Enter command: hessian_seek

cmd.cmd Line 7:
WARNING 1825: Hessian not positive definite. Index: 3

  1. area:  4.86760146957540 energy:  17.6707037309267  scale: 0.829413
Enter command: printf \"FINAL %.17e %.17e %d\\n\", total_energy, 0.0, 2
FINAL 1.76707037309267001e+01 0.00000000000000000e+00 2
Enter command: eigenprobe 0
Eigencounts:    3 <,  0 ==,  190 > 
Enter command: printf \"CONSTRAINTS %.17e %.17e\\n\", total_area, body[1].volume
CONSTRAINTS 4.86760146957540396e+00 1.00000152275569509e+00
Enter command: printf \"CLOCK %.6f\\n\", clock
CLOCK 0.053996
Enter command: foreach vertex vv where id <= 3 do printf \"VERTEX %d %.17e %.17e %.17e\\n\", vv.id, vv.x, vv.y, vv.z
VERTEX 1 1.27810900432312080e-01 1.27810900432312108e-01 1.27810900432312163e-01
VERTEX 2 8.72189099567701076e-01 1.27810900432299035e-01 1.27810900432298868e-01
VERTEX 3 8.72189099567707626e-01 8.72189099567707515e-01 1.27810900432292179e-01
Enter command: print total_area
     4.8676014695754
Enter command: print body[1].volume
     1.0000015227557
Enter command: quit

NOTE: There were warning messages. To review, do \"print warning_messages\"
Enter command: ";

    #[test]
    fn captured_output_reads_back() {
        // The numbers as printed with %.17e, read by Rust's own parser.
        let f = |s: &str| s.parse::<f64>().unwrap();
        let fin = last_numbers(CAPTURED, &["FINAL"], 3).unwrap();
        assert_eq!(fin, [f("1.76707037309267001e+01"), 0.0, 2.0]);
        let c = last_numbers(CAPTURED, &["CONSTRAINTS"], 2).unwrap();
        assert_eq!(
            c,
            [f("4.86760146957540396e+00"), f("1.00000152275569509e+00")]
        );
        assert_eq!(last_numbers(CAPTURED, &["CLOCK"], 1).unwrap(), [0.053996]);
        let v = vertex_rows(CAPTURED, &["VERTEX"]).unwrap();
        assert_eq!(v.len(), 3);
        assert_eq!(
            v[2],
            [
                f("8.72189099567707626e-01"),
                f("8.72189099567707515e-01"),
                f("1.27810900432292179e-01")
            ]
        );
        assert_eq!(count_warnings(CAPTURED), 1);
        assert_eq!(negative_eigenvalues(CAPTURED), Some(3));
        // `print` writes the number alone on its line, indented.
        assert_eq!(
            bare_numbers(CAPTURED),
            [4.867_601_469_575_4, 1.000_001_522_755_7]
        );
        // The echoed commands ("Enter command: printf \"FINAL …") are not output lines.
        assert_eq!(tagged(CAPTURED, &["FINAL"]).count(), 1);
    }

    #[test]
    fn missing_or_bad_lines_say_what_was_expected() {
        let e = last_numbers("CLOCK 1.0\n", &["FINAL"], 3).unwrap_err();
        assert!(
            matches!(&e, EvolverError::Parse { expected, found }
                if expected.contains("`FINAL …` with 3 numbers") && found.contains("CLOCK 1.0")),
            "{e}"
        );
        // A FINAL line with the wrong number of fields does not count.
        assert!(last_numbers("FINAL 1 2\n", &["FINAL"], 3).is_err());
        let e = last_numbers("FINAL nan 0 1\n", &["FINAL"], 3).unwrap_err();
        assert!(matches!(e, EvolverError::NonFinite { .. }), "{e}");
        assert!(e.to_string().contains("FINAL nan 0 1"), "{e}");
        let e = last_numbers("FINAL 1 x 1\n", &["FINAL"], 3).unwrap_err();
        assert!(e.to_string().contains("`x`"), "{e}");
        let e = vertex_rows("VERTEX 0 1 2 3\n", &["VERTEX"]).unwrap_err();
        assert!(e.to_string().contains("vertex id ≥ 1"), "{e}");
        let e = vertex_rows("VERTEX 1 1 inf 3\n", &["VERTEX"]).unwrap_err();
        assert!(matches!(e, EvolverError::NonFinite { .. }), "{e}");
        let e = vertex_rows("F q 1 0 0 0\nF q 3 0 0 0\n", &["F", "q"]).unwrap_err();
        assert!(e.to_string().contains("`F q` line for vertex 2"), "{e}");
        assert!(vertex_rows("", &["VERTEX"]).unwrap().is_empty());
        assert_eq!(negative_eigenvalues("Eigencounts: x\n"), None);
    }

    #[test]
    fn tags_match_whole_words() {
        let text = "FORCE bend 1 1 2 3\nFORCE bendx 1 4 5 6\nFORCES bend 1 7 8 9\n";
        assert_eq!(
            vertex_rows(text, &["FORCE", "bend"]).unwrap(),
            [[1.0, 2.0, 3.0]]
        );
        assert_eq!(tail("a\nb\nc\n", 2), "b | c");
    }
}
