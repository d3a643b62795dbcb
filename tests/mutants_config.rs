//! The exclusions of `.cargo/mutants.toml` still point at the code they excuse.
//!
//! Each exclusion names an equivalent mutant by `file:line:col` (cargo-mutants' names),
//! so an edit above it moves the code and the exclusion silently stops matching: the
//! equivalent mutant is run again (and reported missed), while the reason beside it now
//! describes nothing. This test reads every exclusion that names a position and checks
//! that the source there still holds what the mutant changes: the operator at that line
//! and column (`replace OP with`, `delete OP`), the match guard, or, for a function
//! whose body is replaced, the `fn` a few lines above. It needs no cargo-mutants.

use std::path::Path;

/// The alternatives of a regex built from literals, escapes, `[...]` classes (kept as
/// text) and `( | )` groups: the strings it matches, with escapes resolved. Enough for
/// the exclusions, which use no other regex syntax where they name a position.
fn expand(re: &str) -> Vec<String> {
    /// The strings of one sequence of atoms, read up to a `|` or `)` at this depth.
    fn sequence(s: &[char], i: &mut usize) -> Vec<String> {
        let mut out = vec![String::new()];
        while *i < s.len() && s[*i] != '|' && s[*i] != ')' {
            let atom = if s[*i] == '(' {
                *i += 1;
                let options = alternatives(s, i);
                *i += 1; // the ')'
                options
            } else {
                let c = if s[*i] == '\\' { s[*i + 1] } else { s[*i] };
                *i += if s[*i] == '\\' { 2 } else { 1 };
                vec![c.to_string()]
            };
            out = out
                .iter()
                .flat_map(|p| atom.iter().map(move |a| format!("{p}{a}")))
                .collect();
        }
        out
    }
    /// The strings of `a|b|...`, read up to a `)` at this depth or the end.
    fn alternatives(s: &[char], i: &mut usize) -> Vec<String> {
        let mut out = sequence(s, i);
        while *i < s.len() && s[*i] == '|' {
            *i += 1;
            out.extend(sequence(s, i));
        }
        out
    }
    let s: Vec<char> = re.chars().collect();
    alternatives(&s, &mut 0)
}

/// `(file, line, col, rest)` of an expanded exclusion that names a position.
fn position(name: &str) -> Option<(String, usize, usize, String)> {
    let (file, rest) = name.split_once(".rs:")?;
    let mut parts = rest.splitn(3, ':');
    let line = parts.next()?.parse().ok()?;
    let col = parts.next()?.parse().ok()?;
    Some((
        format!("{file}.rs"),
        line,
        col,
        parts.next()?.trim().to_string(),
    ))
}

#[test]
fn every_positioned_exclusion_points_at_the_code_it_excuses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = std::fs::read_to_string(root.join(".cargo/mutants.toml")).unwrap();
    let exclusions: Vec<&str> = config
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("'src/") && l.ends_with("',"))
        .map(|l| &l[1..l.len() - 2])
        .collect();
    assert!(
        exclusions.len() >= 50,
        "{} exclusions read",
        exclusions.len()
    );
    let (mut checked, mut stale) = (0, Vec::new());
    for re in &exclusions {
        if re.contains("\\d") {
            continue; // names no position (a function's return value anywhere)
        }
        for name in expand(re) {
            let (file, line, col, what) =
                position(&name).unwrap_or_else(|| panic!("no position in {name:?} (from {re})"));
            let src = std::fs::read_to_string(root.join(&file)).unwrap();
            let lines: Vec<&str> = src.lines().collect();
            // (A line or column of 0, which cargo-mutants never gives, reads as no text.)
            let text: String = lines
                .get(line.wrapping_sub(1))
                .map(|l| l.chars().skip(col.wrapping_sub(1)).collect())
                .unwrap_or_default();
            let ok = if let Some(r) = what.strip_prefix("replace match guard ") {
                text.starts_with(r.split(" with ").next().unwrap())
            } else if let Some(r) = what.strip_prefix("delete ") {
                text.starts_with(r.split(' ').next().unwrap())
            } else {
                let r = what.strip_prefix("replace ").unwrap();
                let target = r.split(" with ").next().unwrap();
                match target.split_once(" -> ") {
                    // A function whose body is replaced: its `fn` within 10 lines above.
                    Some((f, _)) => {
                        let fn_name = format!("fn {}", f.rsplit("::").next().unwrap());
                        let above = line.saturating_sub(11)..line.min(lines.len());
                        lines[above].iter().any(|l| l.contains(&fn_name))
                    }
                    None => text.starts_with(target),
                }
            };
            checked += 1;
            if !ok {
                stale.push(format!(
                    "{name}\n    (line {line} from col {col}: {text:?})"
                ));
            }
        }
    }
    assert!(checked >= 60, "{checked} positions checked");
    assert!(
        stale.is_empty(),
        "exclusions in .cargo/mutants.toml that no longer point at their code (update the \
         line:col from `cargo mutants --list --no-config`):\n{}",
        stale.join("\n")
    );
}

#[test]
fn the_expansion_reads_groups_and_escapes() {
    assert_eq!(
        expand(r"src/a\.rs:(1:2|3:4): replace \| with \^ in f"),
        [
            "src/a.rs:1:2: replace | with ^ in f",
            "src/a.rs:3:4: replace | with ^ in f"
        ]
    );
    assert_eq!(
        expand(r"src/m\.rs:5:(6: replace % with /|7: replace \^ with (\||&)) in g"),
        [
            "src/m.rs:5:6: replace % with / in g",
            "src/m.rs:5:7: replace ^ with | in g",
            "src/m.rs:5:7: replace ^ with & in g"
        ]
    );
    assert_eq!(
        position("src/a.rs:10:3: delete - in f"),
        Some(("src/a.rs".into(), 10, 3, "delete - in f".into()))
    );
}
