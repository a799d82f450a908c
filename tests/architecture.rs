//! Checks on the shape of the source tree, read as text (std only, no use of the crate):
//!
//! - the top-level modules of `src/` form layers whose references (`crate::NAME`) point one way,
//!   downwards, with no cycle, so that each layer can be read, tested and changed knowing only the
//!   layers below it;
//! - no function is over 120 lines, so that functions stay split by responsibility;
//! - no source or document cites `../shared/`, a folder beside the author's checkout that a clone
//!   does not have: a clone must hold every source it cites.
//!
//! The first two read code only: comments and the insides of string and char literals are blanked,
//! and test code is left out (files `tests.rs` or under a `tests/` folder, and everything from a
//! `#[cfg(test)]` line to the end of a file, where this project keeps its `mod tests`).

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;

/// The layers of top-level modules, lowest first: a module may use its own layer and lower ones.
const LAYERS: &[&[&str]] = &[
    &["math", "parallel", "shader_types"],
    &["kernel", "particles"],
    &["neighbour"],
    &["dynamics", "stabilisation"],
    &["materials", "integrators"],
    &["boundaries"],
    &["rigid"],
    &["simulation"],
    &["output"],
    &["gpu"],
    &["scenes"],
    &["probes", "world"],
    &["runner"],
];

const MAX_FN_LINES: usize = 120;

/// For each reference from one top-level module to another, the `file:line` of its first use.
type Edges = BTreeMap<(String, String), String>;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The paths, from the root, of the files under the folder `dir`, sorted; hidden folders and
/// build outputs are skipped.
fn files_under(dir: &str) -> Vec<String> {
    let (mut found, mut folders) = (Vec::new(), vec![root().join(dir)]);
    while let Some(folder) = folders.pop() {
        for entry in fs::read_dir(&folder).into_iter().flatten() {
            let path = entry.expect("readable folder").path();
            let name = path.file_name().unwrap().to_string_lossy();
            if !path.is_dir() {
                found.push(path.strip_prefix(root()).unwrap().display().to_string());
            } else if !name.starts_with('.') && name != "target" && name != "__pycache__" {
                folders.push(path);
            }
        }
    }
    found.sort();
    found
}

/// Whether a file is Rust source outside the test-only files.
fn is_code(rel: &str) -> bool {
    rel.ends_with(".rs") && !rel.ends_with("/tests.rs") && !rel.contains("/tests/")
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The leading identifier of `text`, empty if it starts otherwise.
fn word(text: &str) -> &str {
    &text[..text.find(|ch| !is_ident(ch)).unwrap_or(text.len())]
}

/// Fails, listing them, if there are any `problems`.
#[track_caller]
fn report(problems: &[String], what: &str) {
    assert!(
        problems.is_empty(),
        "{} {what}:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

fn line_at(code: &str, index: usize) -> usize {
    1 + code[..index].matches('\n').count()
}

/// The code of a file, line for line: comments (not nested) and the insides of string and char
/// literals blanked, and everything from a `#[cfg(test)]` line on dropped.
fn code_of(rel: &str) -> String {
    let text = fs::read_to_string(root().join(rel)).unwrap();
    let c: Vec<char> = text.chars().collect();
    let at = |i: usize, s: &str| s.chars().zip(i..).all(|(ch, k)| c.get(k) == Some(&ch));
    let starts_word = |i: usize| i == 0 || !is_ident(c[i - 1]);
    let (mut out, mut i) = (String::with_capacity(c.len()), 0);
    while i < c.len() {
        let hashes = c[i + 1..].iter().take_while(|&&ch| ch == '#').count();
        let raw =
            at(i + 1 + hashes, "\"") && (starts_word(i) || at(i - 1, "b") && starts_word(i - 1));
        let (open, close, escapes) = match c[i] {
            '/' if at(i + 1, "/") => (2, "\n".to_string(), false),
            '/' if at(i + 1, "*") => (2, "*/".to_string(), false),
            'r' if raw => (hashes + 2, format!("\"{}", "#".repeat(hashes)), false),
            '"' => (1, "\"".to_string(), true),
            '\'' if at(i + 1, "\\") || at(i + 2, "'") => (1, "'".to_string(), true),
            ch => {
                out.push(ch);
                i += 1;
                continue;
            }
        };
        out.extend(&c[i..i + open]);
        i += open;
        while i < c.len() && !at(i, &close) {
            let width = if escapes && c[i] == '\\' { 2 } else { 1 };
            for &ch in &c[i..c.len().min(i + width)] {
                out.push(if ch == '\n' { '\n' } else { ' ' });
            }
            i += width;
        }
        out.push_str(&close);
        i += close.len();
    }
    let code = out.lines().take_while(|l| l.trim() != "#[cfg(test)]");
    code.collect::<Vec<_>>().join("\n")
}

/// The line and first name of each `crate::` path; a group `crate::{a, b::c}` gives each name.
fn crate_references(code: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        if code[..i].ends_with(|c: char| is_ident(c) || c == '$') {
            continue;
        }
        let (start, mut names, mut depth) = (i + "crate::".len(), Vec::new(), 0);
        for (k, ch) in code[start..].char_indices() {
            depth += i32::from(ch == '{') - i32::from(ch == '}');
            if k == 0 && ch != '{' {
                names.push(start);
            }
            if depth == 0 {
                break;
            } else if depth == 1 && (ch == '{' || ch == ',') {
                names.push(start + k + 1);
            }
        }
        for name in names {
            let name = name + code[name..].len() - code[name..].trim_start().len();
            found.push((line_at(code, name), word(&code[name..]).to_string()));
        }
    }
    found
}

/// The top-level modules under `src/` (src/world.rs: `world`, src/gpu/step.rs: `gpu`) and the
/// references between them.
fn module_graph() -> (BTreeSet<String>, Edges) {
    let module_of = |rel: &str| word(&rel["src/".len()..]).to_string();
    let mut files = files_under("src");
    files.retain(|rel| rel.ends_with(".rs") && rel != "src/lib.rs");
    let modules: BTreeSet<String> = files.iter().map(|rel| module_of(rel)).collect();
    let mut edges = Edges::new();
    for rel in files.iter().filter(|rel| is_code(rel)) {
        let from = module_of(rel);
        for (line, to) in crate_references(&code_of(rel)) {
            if to != from && modules.contains(&to) {
                let site = format!("{rel}:{line}");
                edges.entry((from.clone(), to)).or_insert(site);
            }
        }
    }
    (modules, edges)
}

/// Every elementary cycle, each once, from its first module in sorted order.
fn cycles(modules: &BTreeSet<String>, edges: &Edges) -> Vec<Vec<String>> {
    fn extend(path: &mut Vec<String>, edges: &Edges, found: &mut Vec<Vec<String>>) {
        let (start, last) = (path[0].clone(), path.last().unwrap().clone());
        for (_, to) in edges.keys().filter(|(from, _)| *from == last) {
            if *to == start {
                found.push(path.iter().chain([to]).cloned().collect());
            } else if *to > start && !path.contains(to) {
                path.push(to.clone());
                extend(path, edges, found);
                path.pop();
            }
        }
    }
    let mut found = Vec::new();
    for start in modules {
        extend(&mut vec![start.clone()], edges, &mut found);
    }
    found
}

/// Longest-path layering, lowest first: a module sits one layer above the highest module it uses,
/// and the modules of a cycle share a layer.
fn layering(modules: &BTreeSet<String>, edges: &Edges) -> Vec<Vec<String>> {
    let cycles = cycles(modules, edges);
    let in_cycle =
        |(a, b): &(String, String)| cycles.iter().any(|c| c.contains(a) && c.contains(b));
    let mut level: BTreeMap<&String, usize> = modules.iter().map(|m| (m, 0)).collect();
    let mut changed = true;
    while changed {
        changed = false;
        for edge @ (from, to) in edges.keys() {
            let wanted = level[to] + usize::from(!in_cycle(edge));
            if level[from] < wanted {
                level.insert(from, wanted);
                changed = true;
            }
        }
    }
    let mut layers = vec![Vec::new(); level.values().max().map_or(0, |&top| top + 1)];
    for (module, &l) in &level {
        layers[l].push(module.to_string());
    }
    layers
}

#[test]
fn top_level_modules_form_layers() {
    let (modules, edges) = module_graph();
    println!(
        "{} edges; the current graph's layers, lowest first:",
        edges.len()
    );
    for (l, layer) in layering(&modules, &edges).iter().enumerate() {
        println!("  {l}: {}", layer.join(", "));
    }
    let mut problems = Vec::new();
    for cycle in cycles(&modules, &edges) {
        let mut text = format!("cycle {}", cycle.join(" -> "));
        for w in cycle.windows(2) {
            let site = &edges[&(w[0].clone(), w[1].clone())];
            text += &format!("\n    {} -> {} at {site}", w[0], w[1]);
        }
        problems.push(text);
    }
    let named = LAYERS.concat();
    for module in &modules {
        let count = named.iter().filter(|&&m| m == module).count();
        if count != 1 {
            problems.push(format!(
                "`{module}` is in {count} layers of LAYERS, not one"
            ));
        }
    }
    for name in named.iter().filter(|&&m| !modules.contains(m)) {
        problems.push(format!(
            "LAYERS names `{name}`, not a top-level module of src/"
        ));
    }
    let layer_of = |m: &str| LAYERS.iter().position(|layer| layer.contains(&m));
    for ((from, to), site) in &edges {
        if let (Some(low), Some(high)) = (layer_of(from), layer_of(to))
            && high > low
        {
            problems.push(format!(
                "{site}: `{from}` (layer {low}) uses `{to}` (layer {high})"
            ));
        }
    }
    report(&problems, "problems");
}

/// The name of the function a line of code declares (`pub(crate) const unsafe extern "C" fn name`).
fn declared_fn(line: &str) -> Option<&str> {
    let mut rest = line.trim_start();
    loop {
        let after = rest[word(rest).len()..].trim_start();
        match word(rest) {
            "pub" if after.starts_with('(') => rest = after[after.find(')')? + 1..].trim_start(),
            "extern" if after.starts_with('"') => rest = after[1..].split_once('"')?.1.trim_start(),
            "pub" | "const" | "async" | "unsafe" | "extern" => rest = after,
            "fn" if rest[2..].starts_with(char::is_whitespace) && !word(after).is_empty() => {
                return Some(word(after));
            }
            _ => return None,
        }
    }
}

/// Each function with a body: its first line, name and length in lines, the brace that closes it
/// included; functions nested in it count as part of it.
fn functions(code: &str) -> Vec<(usize, &str, usize)> {
    let bytes = code.as_bytes();
    let (mut found, mut line_start, mut inside_until) = (Vec::new(), 0, 0);
    for (index, line) in code.split('\n').enumerate() {
        let start = line_start;
        line_start += line.len() + 1;
        let Some(name) = declared_fn(line).filter(|_| index >= inside_until) else {
            continue;
        };
        let mut nesting = 0;
        let signature_end = bytes[start..].iter().position(|b| {
            nesting += i32::from(b"([".contains(b)) - i32::from(b")]".contains(b));
            nesting == 0 && b"{;".contains(b)
        });
        let Some(open) = signature_end
            .map(|p| start + p)
            .filter(|&p| bytes[p] == b'{')
        else {
            continue;
        };
        let mut depth = 0;
        let close = bytes[open..].iter().position(|&b| {
            depth += i32::from(b == b'{') - i32::from(b == b'}');
            depth == 0
        });
        inside_until = line_at(code, close.map_or(code.len(), |p| open + p));
        found.push((index + 1, name, inside_until - index));
    }
    found
}

#[test]
fn no_function_over_120_lines() {
    let mut files = files_under("src");
    let crates = files_under("crates");
    files.extend(crates.into_iter().filter(|rel| rel.contains("/src/")));
    let mut long = Vec::new();
    for rel in files.iter().filter(|rel| is_code(rel)) {
        for (line, name, length) in functions(&code_of(rel)) {
            if length > MAX_FN_LINES {
                long.push((length, format!("{rel}:{line} {name} ({length} lines)")));
            }
        }
    }
    long.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    let list: Vec<String> = long.into_iter().map(|(_, entry)| entry).collect();
    report(&list, &format!("functions over {MAX_FN_LINES} lines"));
}

#[test]
fn no_stale_shared_paths() {
    let stale = "../shared/";
    let checked = |rel: &String| match rel.split('/').next() {
        Some("docs") => rel.ends_with(".md"),
        Some("validation") => rel.ends_with(".py") || rel.ends_with(".md"),
        Some("crates") => rel.contains("/src/"),
        _ => true,
    };
    let folders = ["docs", "validation", "src", "crates", "examples", "scenes"];
    let mut files: Vec<String> = folders.iter().flat_map(|d| files_under(d)).collect();
    files.retain(checked);
    files.insert(0, "README.md".to_string());
    let mut offenders = Vec::new();
    for rel in &files {
        let bytes = fs::read(root().join(rel)).unwrap();
        for (n, line) in String::from_utf8_lossy(&bytes).lines().enumerate() {
            if line.contains(stale) {
                offenders.push(format!("{rel}:{}: {}", n + 1, line.trim()));
            }
        }
    }
    report(&offenders, &format!("mentions of `{stale}`"));
}
