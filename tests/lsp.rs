//! `pwac lsp` as a process, spoken to in JSON-RPC over its stdin and stdout: the session of
//! docs/editor.md (initialize, open, change, hover, definition, completion), the diagnostics
//! of every corpus file against `pwac check`'s, and (ignored, `--nocapture`) the latency of
//! the diagnostics after a one-character change.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "a test reports a failure by panicking"
)]

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

/// How long a test waits for one message before it fails.
const TIMEOUT: Duration = Duration::from_secs(60);

struct Client {
    child: Child,
    stdin: ChildStdin,
    rx: Receiver<Value>,
    next_id: i64,
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_pwac"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("pwac lsp starts");
        let stdin = child.stdin.take().unwrap();
        let mut out = BufReader::new(child.stdout.take().unwrap());
        let (tx, rx) = channel();
        std::thread::spawn(move || loop {
            let mut len = None;
            loop {
                let mut line = String::new();
                if out.read_line(&mut line).unwrap_or(0) == 0 {
                    return;
                }
                let line = line.trim();
                if line.is_empty() {
                    break;
                }
                if let Some(v) = line.strip_prefix("Content-Length: ") {
                    len = v.parse::<usize>().ok();
                }
            }
            let mut body = vec![0; len.expect("a Content-Length header")];
            out.read_exact(&mut body).unwrap();
            if tx.send(serde_json::from_slice(&body).unwrap()).is_err() {
                return;
            }
        });
        let mut c = Client {
            child,
            stdin,
            rx,
            next_id: 1,
        };
        let caps = c.request(
            "initialize",
            json!({"processId": null, "rootUri": null, "capabilities": {}}),
        );
        assert!(caps["capabilities"]["hoverProvider"]
            .as_bool()
            .unwrap_or(false));
        c.notify("initialized", json!({}));
        c
    }

    fn send(&mut self, v: &Value) {
        let body = v.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(&json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(&json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        loop {
            let m = self.rx.recv_timeout(TIMEOUT).expect("a response");
            if m["id"] == json!(id) {
                assert!(m.get("error").is_none(), "{m}");
                return m["result"].clone();
            }
        }
    }

    /// The next diagnostics published for `uri` at `version`.
    fn diagnostics(&mut self, uri: &str, version: i64) -> Vec<Value> {
        loop {
            let m = self.rx.recv_timeout(TIMEOUT).expect("diagnostics");
            if m["method"] == "textDocument/publishDiagnostics"
                && m["params"]["uri"] == uri
                && m["params"]["version"] == json!(version)
            {
                return m["params"]["diagnostics"].as_array().unwrap().clone();
            }
        }
    }

    fn open(&mut self, uri: &str, text: &str) -> Vec<Value> {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "pwa", "version": 1, "text": text}}),
        );
        self.diagnostics(uri, 1)
    }

    fn change(&mut self, uri: &str, version: i64, text: &str) {
        self.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": version}, "contentChanges": [{"text": text}]}),
        );
    }

    fn at(&mut self, method: &str, uri: &str, line: usize, character: usize) -> Value {
        let mut p = json!({"textDocument": {"uri": uri}, "position": {"line": line, "character": character}});
        if method == "textDocument/references" {
            p["context"] = json!({"includeDeclaration": true});
        }
        self.request(method, p)
    }

    fn stop(mut self) {
        self.request("shutdown", Value::Null);
        self.notify("exit", Value::Null);
        let status = self.child.wait().unwrap();
        assert!(status.success(), "pwac lsp exits cleanly: {status}");
    }
}

/// (code, line, column) of every diagnostic `pwac check` prints for `text`, 1-based, as
/// miette writes them (`╭─[file:L:C]` under the code line).
fn check_report(text: &str, name: &str) -> Vec<(String, usize, usize)> {
    let dir = std::env::temp_dir().join(format!("pwac-lsp-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_pwac"))
        .arg("check")
        .arg(&path)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    let lines: Vec<&str> = err.lines().collect();
    let mut found = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        // A related diagnostic's code line reads `Error: pwac::…` (or `Warning: …`).
        let code_of = |l: &str| {
            let t = l.trim();
            let t = t
                .strip_prefix("Error: ")
                .or(t.strip_prefix("Warning: "))
                .unwrap_or(t);
            (t.starts_with("pwac::") && !t.contains(' ')).then(|| t.to_string())
        };
        let Some(t) = code_of(l) else {
            continue;
        };
        // The location header, if the diagnostic has a label, comes before the next code.
        // Without a label, the LSP range is the file's start.
        let mut pos = (1, 1);
        for l2 in &lines[i + 1..] {
            let t2 = l2.trim();
            if code_of(l2).is_some() {
                break;
            }
            if let Some(h) = t2.strip_prefix("╭─[") {
                let h = h.trim_end_matches(']');
                let mut parts = h.rsplitn(3, ':');
                let c: usize = parts.next().unwrap().parse().unwrap();
                let l: usize = parts.next().unwrap().parse().unwrap();
                pos = (l, c);
                break;
            }
        }
        found.push((t, pos.0, pos.1));
    }
    found.sort();
    found
}

/// (code, line, column) of LSP diagnostics, 1-based.
fn lsp_report(diags: &[Value]) -> Vec<(String, usize, usize)> {
    let mut v: Vec<(String, usize, usize)> = diags
        .iter()
        .map(|d| {
            // miette's header shows the earliest of the labels: compare with that.
            let mut starts = vec![&d["range"]["start"]];
            if let Some(rel) = d["relatedInformation"].as_array() {
                starts.extend(rel.iter().map(|r| &r["location"]["range"]["start"]));
            }
            let key = |s: &Value| {
                (
                    s["line"].as_u64().unwrap() as usize,
                    s["character"].as_u64().unwrap() as usize,
                )
            };
            let (l, c) = starts.into_iter().map(key).min().unwrap();
            let (l, c) = (l + 1, c + 1);
            (d["code"].as_str().unwrap().to_string(), l, c)
        })
        .collect();
    v.sort();
    v
}

fn corpus(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "pwa"))
        .collect();
    v.sort();
    v
}

const SESSION: &str = "\
system sys {
    state x1 in [-3, 3], x2 in [-2, 2];
    input u in [-1, 1];
    region goal = { 1 <= x1 <= 3, 0 <= x2 <= 2 };
    region bad = { x1 <= k };
    mode m1 on { x1 <= 0 } { x' = 0.5 x + [0; 1] u; }
    mode m2 on { x1 >= 0 } { x' = 0.5 x + [1; 0] u; }
}
spec reach_goal for sys = !bad U goal;
spec other for sys = F nowhere;
";

#[test]
fn a_session_diagnoses_fixes_hovers_jumps_and_completes() {
    let mut c = Client::start();
    let uri = "file:///tmp/session.pwa";
    // Three errors: an unknown constant and two unknown regions.
    let three = SESSION.replace("F nowhere", "F nowhere | F elsewhere");
    let diags = c.open(uri, &three);
    let lsp = lsp_report(&diags);
    assert_eq!(lsp, check_report(&three, "session.pwa"), "{diags:#?}");
    assert_eq!(lsp.len(), 3, "{lsp:?}");
    eprintln!("three errors: {lsp:?}");

    // Fix one (the constant): two remain.
    let text = SESSION.replace("x1 <= k", "x1 <= -2");
    let two = text.replace("F nowhere", "F nowhere | F elsewhere");
    c.change(uri, 2, &two);
    let diags = c.diagnostics(uri, 2);
    let lsp = lsp_report(&diags);
    assert_eq!(lsp, check_report(&two, "session.pwa"));
    assert_eq!(lsp.len(), 2, "{lsp:?}");
    eprintln!("two errors: {lsp:?}");

    // A file without errors for the rest.
    let ok = text.replace("spec other for sys = F nowhere;\n", "");
    c.change(uri, 3, &ok);
    assert!(c.diagnostics(uri, 3).is_empty());

    // Hover on `goal` where the spec uses it: its rows, bounded, and its share of X, which is
    // (2 · 2) / (6 · 4) = 1/6.
    let line = ok
        .lines()
        .position(|l| l.starts_with("spec reach_goal"))
        .unwrap();
    let col = ok.lines().nth(line).unwrap().find("goal;").unwrap();
    let h = c.at("textDocument/hover", uri, line, col + 1);
    let md = h["contents"]["value"].as_str().unwrap();
    eprintln!("hover:\n{md}");
    for row in [
        "-x1 <= -1",
        "x1 <= 3",
        "-x2 <= 0",
        "x2 <= 2",
        "bounded",
        "16.6667% of the volume of X",
    ] {
        assert!(md.contains(row), "{row} in {md}");
    }

    // Definition of the region used in the spec: its declaration.
    let d = c.at("textDocument/definition", uri, line, col + 1);
    let decl_line = ok.lines().position(|l| l.contains("region goal")).unwrap();
    let decl_col = ok.lines().nth(decl_line).unwrap().find("goal").unwrap();
    assert_eq!(d["uri"], uri);
    assert_eq!(
        d["range"]["start"],
        json!({"line": decl_line, "character": decl_col})
    );
    assert_eq!(
        d["range"]["end"],
        json!({"line": decl_line, "character": decl_col + 4})
    );
    let refs = c.at("textDocument/references", uri, decl_line, decl_col);
    assert_eq!(refs.as_array().unwrap().len(), 2, "{refs}");

    // Hover on the spec: co-safe, its DFA and the expanded formula.
    let h = c.at("textDocument/hover", uri, line, 6);
    let md = h["contents"]["value"].as_str().unwrap();
    eprintln!("hover:\n{md}");
    for want in [
        "syntactically co-safe",
        "minimal DFA: 3 states",
        "(!bad U goal)",
    ] {
        assert!(md.contains(want), "{want} in {md}");
    }

    // Completion after `spec s for sys = F `, which does not parse yet.
    let typing = format!("{ok}spec s for sys = F ");
    c.change(uri, 4, &typing);
    let last = typing.lines().count() - 1;
    let items = c.at(
        "textDocument/completion",
        uri,
        last,
        "spec s for sys = F ".len(),
    );
    let labels: Vec<String> = items
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["label"].as_str().unwrap().to_string())
        .collect();
    eprintln!("completion: {labels:?}");
    for want in [
        "goal",
        "bad",
        "reach",
        "reach_avoid",
        "within",
        "F",
        "G",
        "U",
    ] {
        assert!(labels.contains(&want.to_string()), "{want} in {labels:?}");
    }
    assert!(
        !labels.contains(&"m1".to_string()),
        "a mode is no proposition"
    );
    c.stop();
}

#[test]
fn every_corpus_file_gets_the_codes_and_positions_of_pwac_check() {
    let mut c = Client::start();
    let mut files = corpus("tests/err");
    files.extend(corpus("tests/ok"));
    files.extend(corpus("examples"));
    let mut compared = 0;
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else {
            continue; // not UTF-8: a file-level error no editor buffer can hold
        };
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let uri = format!("file:///corpus/{name}");
        let diags = c.open(&uri, &text);
        let lsp = lsp_report(&diags);
        // miette counts columns in characters, LSP in UTF-16 units: equal on these files,
        // which keep non-ASCII text to comments (the UTF-16 test covers the difference).
        assert_eq!(lsp, check_report(&text, &name), "{name}: {diags:#?}");
        for d in &diags {
            assert_eq!(d["source"], "pwac");
            assert!(!d["message"].as_str().unwrap().is_empty());
        }
        compared += 1;
    }
    eprintln!("{compared} files: LSP diagnostics = pwac check's");
    assert!(compared >= 100, "{compared}");
    c.stop();
}

#[test]
fn positions_after_non_ascii_comments_are_in_utf16_units() {
    let mut c = Client::start();
    // `é` is one UTF-16 unit and two bytes, `𝔛` two units and four bytes.
    let text = "// é𝔛 comments: ünïcödé\nsystem s { state x in [0, 1]; /* 𝔛𝔛 é */ region r = { y <= 1 };\n  mode m on { 0 <= x <= 1 } { x' = x; } }\n";
    let diags = c.open("file:///u.pwa", text);
    assert_eq!(diags.len(), 1, "{diags:#?}");
    let line = text.lines().nth(1).unwrap();
    let y = line.find("y <=").unwrap();
    let units = line[..y].encode_utf16().count();
    assert_ne!(units, y, "the line has non-ASCII text before the error");
    assert_eq!(
        diags[0]["range"]["start"],
        json!({"line": 1, "character": units})
    );
    assert_eq!(
        diags[0]["range"]["end"],
        json!({"line": 1, "character": units + 1})
    );
    // And back: a hover on `r` after the comment finds the region.
    let r = line.find("r =").unwrap();
    let fixed = text.replace("y <= 1", "x <= 0.5");
    c.change("file:///u.pwa", 2, &fixed);
    assert!(c.diagnostics("file:///u.pwa", 2).is_empty());
    let h = c.at(
        "textDocument/hover",
        "file:///u.pwa",
        1,
        line[..r].encode_utf16().count(),
    );
    let md = h["contents"]["value"].as_str().unwrap();
    assert!(
        md.contains("region `r`") && md.contains("50.0000% of the volume of X"),
        "{md}"
    );
    c.stop();
}

#[test]
fn a_stdlib_pattern_jumps_into_a_copy_of_the_embedded_source() {
    let mut c = Client::start();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ok/stdlib_all.pwa"),
    )
    .unwrap();
    assert!(c.open("file:///s.pwa", &text).is_empty());
    let line = text
        .lines()
        .position(|l| l.contains("= reach_avoid("))
        .unwrap();
    let col = text
        .lines()
        .nth(line)
        .unwrap()
        .find("= reach_avoid")
        .unwrap()
        + 2;
    let d = c.at("textDocument/definition", "file:///s.pwa", line, col + 2);
    let uri = d["uri"].as_str().unwrap_or_else(|| panic!("{d}"));
    assert!(
        uri.starts_with("file://") && uri.ends_with("/std/reach.pwa"),
        "{uri}"
    );
    let path = uri.trim_start_matches("file://");
    let copy = std::fs::read_to_string(path).unwrap();
    assert_eq!(
        copy,
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("stdlib/reach.pwa"))
            .unwrap()
    );
    let l = d["range"]["start"]["line"].as_u64().unwrap() as usize;
    let ch = d["range"]["start"]["character"].as_u64().unwrap() as usize;
    assert!(copy.lines().nth(l).unwrap()[ch..].starts_with("reach_avoid("));
    // Region references inside the pattern's arguments resolve to the file's regions.
    let b = text.lines().nth(line).unwrap().find("b)").unwrap();
    let d = c.at("textDocument/definition", "file:///s.pwa", line, b);
    assert_eq!(d["uri"], "file:///s.pwa");
    let syms = c.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": "file:///s.pwa"}}),
    );
    let names: Vec<&str> = syms
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert!(
        names.contains(&"line") && names.contains(&"s_visit3"),
        "{names:?}"
    );
    c.stop();
}

/// The median and the largest of some durations, in milliseconds.
fn median_max(mut v: Vec<Duration>) -> (f64, f64) {
    v.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    (ms(v[v.len() / 2]), ms(v[v.len() - 1]))
}

/// A generated file of about `lines` lines: one system on a strip of 50 boxes, one mode per
/// box, regions for half the lines (each a slice of the strip) and specs for the other half
/// (each over two of the first 60 regions, which fit a letter).
fn generated(lines: usize) -> String {
    const MODES: usize = 50;
    let regions = lines / 2 - MODES;
    let mut s = format!(
        "system big {{\n    state x1 in [0, {MODES}], x2 in [0, 1];\n    input u in [-1, 1];\n"
    );
    let w = MODES as f64 / regions as f64;
    for i in 0..regions {
        let a = i as f64 * w;
        s.push_str(&format!(
            "    region r{i} = {{ {a} <= x1 <= {} }};\n",
            a + w
        ));
    }
    for i in 0..MODES {
        s.push_str(&format!(
            "    mode m{i} on {{ {i} <= x1 <= {} }} {{ x1' = x1 + 0.5 u; x2' = 0.5 x2; }}\n",
            i + 1
        ));
    }
    s.push_str("}\n");
    for i in 0..lines / 2 {
        s.push_str(&format!(
            "spec s{i} for big = !r{} U r{};\n",
            i % 60,
            (i + 7) % 60
        ));
    }
    s
}

/// Latency of the diagnostics after a one-character change (an edit inside a comment, so
/// that the file stays valid), for every example and a generated 5,000-line file: from
/// sending `didChange` to receiving `publishDiagnostics` (the debounce included).
#[test]
#[ignore = "a measurement: cargo test --release --test it lsp:: -- --ignored --nocapture"]
fn latency_of_diagnostics_after_a_one_character_change() {
    let mut c = Client::start();
    let mut files: Vec<(String, String)> = corpus("examples")
        .iter()
        .map(|f| {
            (
                f.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read_to_string(f).unwrap(),
            )
        })
        .collect();
    files.push(("generated-5000.pwa".into(), generated(5000)));
    // Enough rounds for a median; the generated file takes about a second each.
    const ROUNDS: i64 = 11;
    let mut all_examples = Vec::new();
    for (name, text) in &files {
        let uri = format!("file:///bench/{name}");
        let first = c.open(&uri, text);
        let mut times = Vec::new();
        for v in 2..=ROUNDS + 1 {
            let edited = format!("{text}//{}\n", if v % 2 == 0 { "a" } else { "b" });
            let t = Instant::now();
            c.change(&uri, v, &edited);
            let d = c.diagnostics(&uri, v);
            times.push(t.elapsed());
            assert_eq!(d.len(), first.len());
            assert!(first.is_empty(), "{name}: {first:?}");
        }
        let (med, max) = median_max(times.clone());
        eprintln!(
            "{name:24} {:6} lines  median {med:7.1} ms  max {max:7.1} ms",
            text.lines().count()
        );
        if !name.starts_with("generated") {
            all_examples.extend(times);
        }
    }
    let (med, max) = median_max(all_examples);
    eprintln!(
        "all examples: median {med:.1} ms, max {max:.1} ms (debounce {} ms included)",
        pwac::lsp::DEBOUNCE.as_millis()
    );
    c.stop();
}

/// A YAML double-quoted scalar (JSON's string escapes are YAML's).
fn yq(s: &str) -> String {
    serde_json::to_string(s).unwrap()
}

/// The scope of capture 0 and the other captures of a TextMate rule, as Sublime writes them.
fn sublime_captures(rule: &Value, key: &str, name: Option<&str>, ind: &str, out: &mut String) {
    let caps = rule[key].as_object();
    let whole = caps
        .and_then(|c| c.get("0"))
        .and_then(|c| c["name"].as_str());
    let scope: Vec<&str> = name.into_iter().chain(whole).collect();
    if !scope.is_empty() {
        out.push_str(&format!("{ind}  scope: {}\n", scope.join(" ")));
    }
    let rest: Vec<(&String, &Value)> = caps
        .map(|c| c.iter().filter(|(k, _)| *k != "0").collect())
        .unwrap_or_default();
    if !rest.is_empty() {
        out.push_str(&format!("{ind}  captures:\n"));
        for (k, v) in rest {
            out.push_str(&format!("{ind}    {k}: {}\n", v["name"].as_str().unwrap()));
        }
    }
}

/// One TextMate rule as Sublime context entries: `match` as `match`, `begin`/`end` as a
/// `match` that pushes an anonymous context (its `name` as meta scope, `end` first, so that it
/// wins ties as in TextMate, then its patterns), `include: #x` as `include: x`.
fn sublime_rule(rule: &Value, ind: &str, out: &mut String) {
    if let Some(inc) = rule["include"].as_str() {
        let target = if inc == "$self" {
            "main"
        } else {
            inc.trim_start_matches('#')
        };
        out.push_str(&format!("{ind}- include: {target}\n"));
    } else if let Some(m) = rule["match"].as_str() {
        out.push_str(&format!("{ind}- match: {}\n", yq(m)));
        sublime_captures(rule, "captures", rule["name"].as_str(), ind, out);
    } else if let Some(b) = rule["begin"].as_str() {
        out.push_str(&format!("{ind}- match: {}\n", yq(b)));
        sublime_captures(rule, "beginCaptures", None, ind, out);
        out.push_str(&format!("{ind}  push:\n"));
        let inner = format!("{ind}    ");
        if let Some(n) = rule["name"].as_str() {
            out.push_str(&format!("{inner}- meta_scope: {n}\n"));
        }
        let end = rule["end"].as_str().expect("a begin rule has an end");
        out.push_str(&format!("{inner}- match: {}\n", yq(end)));
        sublime_captures(rule, "endCaptures", None, &inner, out);
        out.push_str(&format!("{inner}  pop: true\n"));
        for r in rule["patterns"].as_array().into_iter().flatten() {
            sublime_rule(r, &inner, out);
        }
    } else if let Some(ps) = rule["patterns"].as_array() {
        for r in ps {
            sublime_rule(r, ind, out);
        }
    } else {
        panic!("a rule the conversion does not know: {rule}");
    }
}

/// The grammar of editors/vscode as a `.sublime-syntax`, which syntect loads.
fn grammar_as_sublime(tm: &Value) -> String {
    let mut out = format!(
        "%YAML 1.2\n---\nname: {}\nscope: {}\nfile_extensions: [pwa]\ncontexts:\n  main:\n",
        tm["name"].as_str().unwrap(),
        tm["scopeName"].as_str().unwrap()
    );
    for r in tm["patterns"].as_array().unwrap() {
        sublime_rule(r, "    ", &mut out);
    }
    for (name, rule) in tm["repository"].as_object().unwrap() {
        out.push_str(&format!("  {name}:\n"));
        sublime_rule(rule, "    ", &mut out);
    }
    out
}

/// The scope stack after each line of `text`, and every token scoped `invalid.illegal`.
fn tokenise(set: &syntect::parsing::SyntaxSet, text: &str) -> (Vec<String>, Vec<(usize, String)>) {
    use syntect::parsing::{ParseState, ScopeStack};
    let syntax = set.find_syntax_by_extension("pwa").unwrap();
    let mut state = ParseState::new(syntax);
    let mut stack = ScopeStack::new();
    let illegal = syntect::parsing::Scope::new("invalid.illegal.pwa").unwrap();
    let mut bad = Vec::new();
    let mut open = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let ops = state.parse_line(line, set).unwrap();
        let mut last = 0;
        for (at, op) in &ops {
            if stack.as_slice().contains(&illegal) {
                bad.push((n + 1, line[last..*at].to_string()));
            }
            stack.apply(op).unwrap();
            last = *at;
        }
        open = stack.as_slice().iter().map(|s| s.build_string()).collect();
    }
    (open, bad)
}

#[test]
fn the_textmate_grammar_tokenises_every_example_without_an_unmatched_region() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tm: Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("editors/vscode/syntaxes/pwa.tmLanguage.json")).unwrap(),
    )
    .unwrap();
    let yaml = grammar_as_sublime(&tm);
    let def = syntect::parsing::SyntaxDefinition::load_from_str(&yaml, false, None)
        .unwrap_or_else(|e| panic!("{e}\n{yaml}"));
    let mut b = syntect::parsing::SyntaxSetBuilder::new();
    b.add(def);
    let set = b.build();
    // The check can fail: an unclosed region and a character no rule knows are both seen.
    let (open, _) = tokenise(&set, "system s { region r = { x <= 1 };\n");
    assert!(open.iter().any(|s| s == "meta.block.pwa"), "{open:?}");
    let (_, bad) = tokenise(
        &set,
        "region r = { x ≤ 1 };\n/* ≤ in a comment is fine */\n",
    );
    assert_eq!(bad, vec![(1, "≤".to_string())]);

    let mut files = corpus("examples");
    files.extend(corpus("tests/ok"));
    files.extend(corpus("stdlib"));
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let (open, bad) = tokenise(&set, &text);
        assert_eq!(
            open,
            vec!["source.pwa".to_string()],
            "{}: a region is still open at the end",
            f.display()
        );
        assert!(
            bad.is_empty(),
            "{}: characters no rule matches: {bad:?}",
            f.display()
        );
    }
    eprintln!(
        "{} files tokenised, every region closed, no illegal character",
        files.len()
    );
}
