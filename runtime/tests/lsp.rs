//! `lm lsp` driven as an editor drives it: the binary spawned, JSON-RPC
//! with `Content-Length` framing over its standard input and output.

use lm::check::builtins::Builtin;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

/// Longest wait for one message: a hung server fails the test, it does not
/// hang it.
const WAIT: Duration = Duration::from_secs(60);

struct Client {
    child: Child,
    stdin: ChildStdin,
    incoming: Receiver<Value>,
    /// Messages read while waiting for another one.
    kept: Vec<Value>,
    next_id: i64,
}

fn uri(path: &Path) -> String {
    let mut out = String::from("file://");
    for b in path.to_str().unwrap().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_lm"))
            .args(["lsp", "--stdio"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("lm lsp starts");
        let stdin = child.stdin.take().unwrap();
        let stdout = child.stdout.take().unwrap();
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let mut r = BufReader::new(stdout);
            loop {
                let mut len = None;
                loop {
                    let mut line = String::new();
                    if r.read_line(&mut line).unwrap_or(0) == 0 {
                        return;
                    }
                    let line = line.trim_end();
                    if line.is_empty() {
                        break;
                    }
                    if let Some(v) = line.strip_prefix("Content-Length: ") {
                        len = v.parse::<usize>().ok();
                    }
                }
                let mut body = vec![0; len.expect("a Content-Length header")];
                if r.read_exact(&mut body).is_err() {
                    return;
                }
                let v: Value = serde_json::from_slice(&body).expect("a JSON body");
                if tx.send(v).is_err() {
                    return;
                }
            }
        });
        let mut c = Client {
            child,
            stdin,
            incoming: rx,
            kept: Vec::new(),
            next_id: 0,
        };
        let init = c.request(
            "initialize",
            json!({ "processId": null, "rootUri": null, "capabilities": {} }),
        );
        let caps = &init["result"]["capabilities"];
        assert_eq!(caps["hoverProvider"], json!(true), "{init}");
        assert_eq!(caps["definitionProvider"], json!(true), "{init}");
        assert_eq!(caps["documentFormattingProvider"], json!(true), "{init}");
        assert_eq!(caps["positionEncoding"], json!("utf-16"), "{init}");
        c.notify("initialized", json!({}));
        c
    }

    fn send(&mut self, v: Value) {
        let body = v.to_string();
        write!(self.stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        self.stdin.flush().unwrap();
    }

    fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    fn request(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        self.send(json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        self.wait(|m| m.get("id") == Some(&json!(id)) && m.get("method").is_none())
    }

    /// The first message (already read or to come) that `want` accepts.
    fn wait(&mut self, want: impl Fn(&Value) -> bool) -> Value {
        if let Some(i) = self.kept.iter().position(&want) {
            return self.kept.remove(i);
        }
        loop {
            let m = self
                .incoming
                .recv_timeout(WAIT)
                .expect("lm lsp answers in time");
            if want(&m) {
                return m;
            }
            self.kept.push(m);
        }
    }

    /// The next diagnostics published for `uri`.
    fn diagnostics(&mut self, uri: &str) -> Vec<Value> {
        let m = self.wait(|m| {
            m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri
        });
        m["params"]["diagnostics"].as_array().unwrap().clone()
    }

    fn open(&mut self, path: &Path, text: &str) -> String {
        let u = uri(path);
        self.notify(
            "textDocument/didOpen",
            json!({ "textDocument": { "uri": u, "languageId": "lm", "version": 1, "text": text } }),
        );
        u
    }

    fn change(&mut self, uri: &str, version: i32, text: &str) {
        self.notify(
            "textDocument/didChange",
            json!({ "textDocument": { "uri": uri, "version": version },
                    "contentChanges": [ { "text": text } ] }),
        );
    }

    fn at(&mut self, method: &str, uri: &str, line: u32, character: u32) -> Value {
        self.request(
            method,
            json!({ "textDocument": { "uri": uri }, "position": { "line": line, "character": character } }),
        )
    }

    /// shutdown then exit; the process's exit code.
    fn finish(mut self) -> i32 {
        let r = self.request("shutdown", Value::Null);
        assert_eq!(r["result"], Value::Null, "{r}");
        self.notify("exit", Value::Null);
        self.wait_exit()
    }

    fn wait_exit(mut self) -> i32 {
        drop(self.stdin);
        for _ in 0..600 {
            if let Some(s) = self.child.try_wait().unwrap() {
                return s.code().unwrap_or(-1);
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        let _ = self.child.kill();
        panic!("lm lsp did not exit");
    }
}

/// The UTF-16 position of byte `offset` of `text`, counted independently
/// of the server.
fn utf16(text: &str, offset: usize) -> (u32, u32) {
    let before = &text[..offset];
    let line = before.matches('\n').count() as u32;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, text[start..offset].encode_utf16().count() as u32)
}

fn pos(v: &Value) -> (u32, u32) {
    (
        v["line"].as_u64().unwrap() as u32,
        v["character"].as_u64().unwrap() as u32,
    )
}

const MAIN: &str = "CO le programme : é𝑥 ;
PROGRAMME PRINCIPAL;
EXT PROCEDURE AJOUTER(ENTIER);
INCLURE \"decl.lm\";
ENTIER TOTAL;
REEL ECHELLE;
DEBUT
TOTAL := 0;
ECHELLE := SQRT(2.) + DÉCALAGE;
AJOUTER(4);
CO é𝑥 ; ECRIRE INCONNU;
FIN;
";

const AJOUTER: &str = "PROCEDURE AJOUTER(ENTIER N);
EXT ENTIER TOTAL;
DEBUT
TOTAL := TOTAL + N;
FIN;
";

const DECL: &str = "CO déclarations incluses;\nREEL DÉCALAGE;\n";

fn project() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_path_buf();
    std::fs::write(d.join("principal.lm"), MAIN).unwrap();
    std::fs::write(d.join("ajouter.lm"), AJOUTER).unwrap();
    std::fs::write(d.join("decl.lm"), DECL).unwrap();
    (dir, d)
}

#[test]
fn an_editor_session() {
    let (_keep, dir) = project();
    let mut c = Client::start();
    let main = c.open(&dir.join("principal.lm"), MAIN);

    // One error, at the undeclared name, its columns in UTF-16 (`é` one
    // unit, `𝑥` two, before it on the line).
    let d = c.diagnostics(&main);
    assert_eq!(d.len(), 1, "{d:?}");
    assert!(d[0]["message"]
        .as_str()
        .unwrap()
        .contains("`INCONNU` is not declared"));
    assert_eq!(d[0]["severity"], 1);
    let at = MAIN.find("INCONNU").unwrap();
    assert_eq!(pos(&d[0]["range"]["start"]), utf16(MAIN, at));
    assert_eq!(
        pos(&d[0]["range"]["end"]),
        utf16(MAIN, at + "INCONNU".len())
    );
    assert_eq!(pos(&d[0]["range"]["start"]), (10, 16));

    // Hover: a variable's type and declaration.
    let (l, ch) = utf16(MAIN, MAIN.find("ECHELLE :=").unwrap() + 2);
    let h = c.at("textDocument/hover", &main, l, ch);
    let text = h["result"]["contents"]["value"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(text.contains("REEL ECHELLE"), "{text}");
    assert!(text.contains("global variable of `PRINCIPAL`"), "{text}");
    assert!(text.contains("principal.lm:6:6"), "{text}");

    // Hover: a built-in's doc, from the table of built-ins.
    let (l, ch) = utf16(MAIN, MAIN.find("SQRT").unwrap() + 1);
    let h = c.at("textDocument/hover", &main, l, ch);
    let text = h["result"]["contents"]["value"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        text.contains(Builtin::lookup("SQRT").unwrap().doc()),
        "{text}"
    );
    assert!(text.contains("SQRT: REEL"), "{text}");

    // Go to definition: an EXT unit, in the other file of the folder.
    let (l, ch) = utf16(MAIN, MAIN.find("AJOUTER(4)").unwrap() + 3);
    let r = c.at("textDocument/definition", &main, l, ch);
    assert_eq!(r["result"]["uri"], uri(&dir.join("ajouter.lm")), "{r}");
    assert_eq!(pos(&r["result"]["range"]["start"]), (0, 10), "{r}");

    // ... a name declared in an INCLURE'd file.
    let (l, ch) = utf16(MAIN, MAIN.find("DÉCALAGE;").unwrap() + 1);
    let r = c.at("textDocument/definition", &main, l, ch);
    assert_eq!(r["result"]["uri"], uri(&dir.join("decl.lm")), "{r}");
    assert_eq!(
        pos(&r["result"]["range"]["start"]),
        utf16(DECL, DECL.find("DÉCALAGE").unwrap())
    );

    // ... and from the unit, an EXT global to the PROGRAMME's declaration.
    let unit = c.open(&dir.join("ajouter.lm"), AJOUTER);
    let (l, ch) = utf16(AJOUTER, AJOUTER.find("TOTAL +").unwrap());
    let r = c.at("textDocument/definition", &unit, l, ch);
    assert_eq!(r["result"]["uri"], main, "{r}");
    assert_eq!(pos(&r["result"]["range"]["start"]), (4, 7), "{r}");

    // Open buffers over disk: the included file as edited, unsaved,
    // declares INCONNU: the program's error goes.
    let decl = c.open(&dir.join("decl.lm"), DECL);
    let edited = format!("{DECL}ENTIER INCONNU;\n");
    c.change(&decl, 2, &edited);
    loop {
        let d = c.diagnostics(&main);
        if d.is_empty() {
            break;
        }
    }
    // ... and a unit only in a buffer is where its EXT name leads.
    let neuf_path = dir.join("neuf.lm");
    let neuf = c.open(&neuf_path, "PROCEDURE NEUF;\nDEBUT\nFIN;\n");
    let with_neuf = MAIN.replace(
        "EXT PROCEDURE AJOUTER(ENTIER);",
        "EXT PROCEDURE AJOUTER(ENTIER);\nEXT PROCEDURE NEUF;",
    );
    c.change(
        &main,
        2,
        &with_neuf.replace("AJOUTER(4);", "AJOUTER(4); NEUF;"),
    );
    let (l, ch) = utf16(&with_neuf, with_neuf.find("AJOUTER(4)").unwrap());
    let r = c.at("textDocument/definition", &main, l, ch + 13);
    assert_eq!(r["result"]["uri"], neuf, "{r}");

    c.finish_ok();
}

impl Client {
    fn finish_ok(self) {
        assert_eq!(self.finish(), 0, "exit after shutdown is status 0");
    }
}

#[test]
fn formatting_and_translation_go_through_lm_fmt() {
    let dir = tempfile::tempdir().unwrap();
    let text = "PROGRAMME P;\nREAL X;\nBEGIN\nSI X > 1 ALORS X := 2; FINSI;\nFIN;\n";
    let path = dir.path().join("mixte.lm");
    let mut c = Client::start();
    let u = c.open(&path, text);
    // The main table is French (more French keywords): REAL, BEGIN go.
    let want = lm::fmt::rewrite(text, lm::diagnostic::FileId(0), None).unwrap();
    assert_eq!(
        want,
        "PROGRAMME P;\nREEL X;\nDEBUT\nSI X > 1 ALORS X := 2; FINSI;\nFIN;\n"
    );
    let r = c.request(
        "textDocument/formatting",
        json!({ "textDocument": { "uri": u }, "options": { "tabSize": 4, "insertSpaces": true } }),
    );
    let edits = r["result"].as_array().unwrap();
    assert_eq!(edits.len(), 1, "{r}");
    assert_eq!(edits[0]["newText"], want);
    assert_eq!(pos(&edits[0]["range"]["start"]), (0, 0));
    assert_eq!(pos(&edits[0]["range"]["end"]), (5, 0));

    // fr -> en: the command asks the editor to apply the edit.
    let r = c.request(
        "workspace/executeCommand",
        json!({ "command": "lm.translate", "arguments": [u, "en"] }),
    );
    assert_eq!(r["result"], Value::Null, "{r}");
    let apply = c.wait(|m| m["method"] == "workspace/applyEdit");
    let new = &apply["params"]["edit"]["changes"][&u][0]["newText"];
    assert_eq!(
        new,
        "PROGRAM P;\nREAL X;\nBEGIN\nIF X > 1 THEN X := 2; ENDIF;\nEND;\n"
    );
    // the code actions offer both tables
    let r = c.request(
        "textDocument/codeAction",
        json!({ "textDocument": { "uri": u },
                "range": { "start": { "line": 0, "character": 0 }, "end": { "line": 0, "character": 0 } },
                "context": { "diagnostics": [] } }),
    );
    assert_eq!(r["result"].as_array().unwrap().len(), 2, "{r}");

    // A file with a syntax error is not formatted: an error, not an edit.
    c.change(&u, 2, "PROGRAMME P;\nDEBUT\nSI ALORS;\nFIN;\n");
    let r = c.request(
        "textDocument/formatting",
        json!({ "textDocument": { "uri": u }, "options": { "tabSize": 4, "insertSpaces": true } }),
    );
    assert!(r["error"]["message"]
        .as_str()
        .unwrap()
        .contains("syntax errors"));
    c.finish_ok();
}

#[test]
fn exit_without_shutdown_is_status_1() {
    let mut c = Client::start();
    c.notify("exit", Value::Null);
    assert_eq!(c.wait_exit(), 1);
}

/// The checker beside `lm` (cargo puts the workspace's binaries together).
fn sibling(name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_BIN_EXE_lm")).with_file_name(name);
    p.is_file().then_some(p)
}

#[test]
fn lmg_and_lmt_files_get_their_checkers_diagnostics() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = Client::start();

    // A syntax error of an .lmg: the LM parser's, here.
    let geo = "PROGRAMME p;\n  OBJET pièce\nDEBUT\nFIN;\n";
    let g = c.open(&dir.path().join("a.lmg"), geo);
    let d = c.diagnostics(&g);
    assert!(!d.is_empty(), "{d:?}");
    assert_eq!(d[0]["severity"], 1, "{d:?}");

    // No model for the object: lmgeo's diagnostic, on the name.
    let geo = "PROGRAMME p;\n  OBJET pièce;\nDEBUT\nFIN;\n";
    c.change(&g, 2, geo);
    let d = c.diagnostics(&g);
    assert_eq!(d.len(), 1, "{d:?}");
    let msg = d[0]["message"].as_str().unwrap();
    if sibling("lmgeo").is_some() {
        assert!(msg.contains("no model for `pièce`"), "{msg}");
        assert_eq!(pos(&d[0]["range"]["start"]), (1, 8));
        assert_eq!(pos(&d[0]["range"]["end"]), (1, 13));
    } else {
        assert!(msg.contains("lmgeo was found neither"), "{msg}");
    }

    let lmt = "TRAJECTOIRE t;\nPERIODE 10*MS;\nLIMITES VITESSE 300, ACCELERATION 2000;\n\
               SEGMENT C DE 0 A 1;\n   X = C; Y = 0; Z = 0; V = 10; X = 2*C;\nFINSEGMENT;\nFIN;\n";
    let t = c.open(&dir.path().join("b.lmt"), lmt);
    let d = c.diagnostics(&t);
    assert_eq!(d.len(), 1, "{d:?}");
    let msg = d[0]["message"].as_str().unwrap();
    if sibling("lmtraj").is_some() {
        assert!(msg.contains("X is given twice in segment 1"), "{msg}");
        assert_eq!(pos(&d[0]["range"]["start"]), (4, 36));
    } else {
        assert!(msg.contains("lmtraj was found neither"), "{msg}");
    }
    // The fixed specification has no diagnostic (and its table is not
    // written next to it).
    c.change(&t, 2, &lmt.replace(" X = 2*C;", ""));
    let d = c.diagnostics(&t);
    if sibling("lmtraj").is_some() {
        assert!(d.is_empty(), "{d:?}");
    }
    assert!(!dir.path().join("b.traj").exists());
    c.finish_ok();
}

/// A small deterministic generator (xorshift): the same edits every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

#[test]
fn random_edits_never_break_the_server() {
    let (_keep, dir) = project();
    let mut c = Client::start();
    let main = c.open(&dir.join("principal.lm"), MAIN);
    let pieces = [
        "DEBUT",
        "FIN;",
        "SI",
        "ALORS",
        "\"",
        "CO",
        ";",
        "é",
        "𝑥",
        "\n",
        "(",
        ")",
        "INCLURE \"",
        "decl.lm\";",
        "EXT",
        "PROCEDURE",
        "TRSF(",
        "1.5e",
        "AJOUTER",
        ":=",
        "  ",
        "\r\n",
        "ÉCART",
        "TABLEAU(99999999999999999999)",
        "DEPLACER ROBOT A",
        "QUAND",
        "CODEBUT",
        "-",
        "*",
        "/",
    ];
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut text: Vec<char> = MAIN.chars().collect();
    for version in 2..260 {
        // an edit: delete a run, insert a piece, or both
        let at = rng.below(text.len() + 1);
        let del = rng.below(6).min(text.len() - at.min(text.len()));
        if rng.below(3) > 0 {
            text.drain(at..at + del);
        }
        let piece: Vec<char> = pieces[rng.below(pieces.len())].chars().collect();
        let at = rng.below(text.len() + 1);
        text.splice(at..at, piece);
        let s: String = text.iter().collect();
        c.change(&main, version, &s);
        // requests at random positions, some past the text's end
        let lines = s.lines().count() as u32 + 2;
        for method in [
            "textDocument/hover",
            "textDocument/definition",
            "textDocument/hover",
        ] {
            let l = rng.below(lines as usize) as u32;
            let ch = rng.below(40) as u32;
            let r = c.at(method, &main, l, ch);
            assert!(
                r.get("error").is_none(),
                "{method} at {l}:{ch} of\n{s}\n{r}"
            );
        }
        if version % 10 == 0 {
            let r = c.request(
                "textDocument/formatting",
                json!({ "textDocument": { "uri": main }, "options": { "tabSize": 4, "insertSpaces": true } }),
            );
            let internal = r["error"]["code"] == json!(-32603);
            assert!(!internal, "formatting of\n{s}\n{r}");
        }
    }
    // still answering, and the last text's diagnostics came
    let _ = c.diagnostics(&main);
    c.finish_ok();
}
