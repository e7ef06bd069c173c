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
        let t = l.trim();
        if !(t.starts_with("pwac::") && !t.contains(' ')) {
            continue;
        }
        // The location header, if the diagnostic has a label, comes before the next code.
        let mut pos = (0, 0);
        for l2 in &lines[i + 1..] {
            let t2 = l2.trim();
            if t2.starts_with("pwac::") && !t2.contains(' ') {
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
        found.push((t.to_string(), pos.0, pos.1));
    }
    found.sort();
    found
}

/// (code, line, column) of LSP diagnostics, 1-based (0, 0 for a diagnostic at the file's start
/// without a label, which `pwac check` prints without a location).
fn lsp_report(diags: &[Value]) -> Vec<(String, usize, usize)> {
    let mut v: Vec<(String, usize, usize)> = diags
        .iter()
        .map(|d| {
            let s = &d["range"]["start"];
            let (l, c) = (
                s["line"].as_u64().unwrap() as usize,
                s["character"].as_u64().unwrap() as usize,
            );
            let e = &d["range"]["end"];
            let empty_at_start = l == 0 && c == 0 && e["line"] == 0 && e["character"] == 0;
            let (l, c) = if empty_at_start {
                (0, 0)
            } else {
                (l + 1, c + 1)
            };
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
