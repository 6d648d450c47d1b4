//! `lm lsp`: the language server of `.lm`, `.lmg` and `.lmt` files, over
//! standard input and output (JSON-RPC, the `lsp-server` transport).
//!
//! This file is the transport: it reads requests and notifications, asks
//! [`analysis::Workspace`] and writes the answers. Diagnostics are computed
//! once the queue of incoming messages is empty, so a burst of keystrokes
//! costs one check. Exit status: 0 after `shutdown` then `exit`, 1 for an
//! `exit` without `shutdown` or a broken connection (the protocol's rule).

mod analysis;
mod external;
mod text;
mod uri;

use analysis::{AnswerError, Settings, Workspace};
use clap::Args;
use lm::syntax::token::Lang;
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::Notification as _;
use lsp_types::request::Request as _;
use lsp_types::{
    notification, request, CodeAction, CodeActionKind, CodeActionOrCommand, CodeActionParams,
    CodeActionProviderCapability, Command, DidChangeTextDocumentParams, DidCloseTextDocumentParams,
    DidOpenTextDocumentParams, DocumentFormattingParams, ExecuteCommandOptions,
    ExecuteCommandParams, GotoDefinitionParams, GotoDefinitionResponse, HoverParams,
    HoverProviderCapability, InitializeParams, OneOf, PositionEncodingKind,
    PublishDiagnosticsParams, ServerCapabilities, TextDocumentSyncCapability, TextDocumentSyncKind,
    Uri, WorkspaceEdit,
};
use std::collections::{BTreeSet, HashMap};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::process::ExitCode;

/// The command that rewrites a document's keywords into one table:
/// arguments `[uri, "fr" | "en"]`.
pub const TRANSLATE: &str = "lm.translate";

#[derive(Args)]
pub struct LspArgs {
    /// Talk over standard input and output (the only transport; editors'
    /// clients pass it).
    #[arg(long)]
    stdio: bool,
}

pub fn run(_args: LspArgs) -> ExitCode {
    let (conn, io) = Connection::stdio();
    let status = serve(&conn);
    drop(conn);
    let _ = io.join();
    status
}

fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        position_encoding: Some(PositionEncodingKind::UTF16),
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        document_formatting_provider: Some(OneOf::Left(true)),
        code_action_provider: Some(CodeActionProviderCapability::Simple(true)),
        execute_command_provider: Some(ExecuteCommandOptions {
            commands: vec![TRANSLATE.to_string()],
            ..ExecuteCommandOptions::default()
        }),
        ..ServerCapabilities::default()
    }
}

/// `initializationOptions`: `{ "cell": "path/to/cell.toml" }` gives the
/// checker the cell's channel names, as `lm check --cell`.
fn settings(params: &InitializeParams) -> Settings {
    let mut settings = Settings::default();
    let cell = params
        .initialization_options
        .as_ref()
        .and_then(|o| o.get("cell"))
        .and_then(|c| c.as_str());
    if let Some(path) = cell {
        let opts = lm::cell::CellOptions::from_env();
        if let Ok(cell) = lm::cell::Cell::load(std::path::Path::new(path), &opts) {
            settings.check = crate::compile::options_for_cell(&cell);
        }
    }
    settings
}

struct Server<'c> {
    conn: &'c Connection,
    ws: Workspace,
    /// Documents whose diagnostics are to be published.
    dirty: BTreeSet<String>,
    /// The URI of each dirty document, by key.
    uris: HashMap<String, Uri>,
    next_id: i32,
}

fn serve(conn: &Connection) -> ExitCode {
    let caps = match serde_json::to_value(capabilities()) {
        Ok(c) => c,
        Err(_) => return ExitCode::from(1),
    };
    let Ok(init) = conn.initialize(caps) else {
        return ExitCode::from(1);
    };
    let params: InitializeParams = serde_json::from_value(init).unwrap_or_default();
    let mut server = Server {
        conn,
        ws: Workspace::new(settings(&params), external::Tools::find()),
        dirty: BTreeSet::new(),
        uris: HashMap::new(),
        next_id: 0,
    };
    loop {
        let Ok(msg) = conn.receiver.recv() else {
            // the client went away without `exit`
            return ExitCode::from(1);
        };
        match msg {
            Message::Request(req) => match conn.handle_shutdown(&req) {
                Ok(true) => return ExitCode::SUCCESS,
                Ok(false) => server.request(req),
                Err(_) => return ExitCode::from(1),
            },
            Message::Notification(n) if n.method == notification::Exit::METHOD => {
                return ExitCode::from(1);
            }
            Message::Notification(n) => server.notification(n),
            // answers to our workspace/applyEdit: nothing to do
            Message::Response(_) => {}
        }
        if conn.receiver.is_empty() {
            server.publish();
        }
    }
}

impl Server<'_> {
    fn send(&self, msg: Message) {
        // A closed channel means the client is gone: the loop ends on the
        // next receive.
        let _ = self.conn.sender.send(msg);
    }

    fn request(&mut self, req: Request) {
        let id = req.id.clone();
        let method = req.method.clone();
        let answer = catch_unwind(AssertUnwindSafe(|| self.answer(req)));
        let response = match answer {
            Ok(Ok(value)) => Response::new_ok(id, value),
            Ok(Err((code, message))) => Response::new_err(id, code as i32, message),
            Err(_) => Response::new_err(
                id,
                ErrorCode::InternalError as i32,
                format!("lm lsp failed on this input while answering {method} (a bug: the session goes on)"),
            ),
        };
        self.send(Message::Response(response));
    }

    fn answer(&mut self, req: Request) -> Result<serde_json::Value, (ErrorCode, String)> {
        fn params<P: serde::de::DeserializeOwned>(req: Request) -> Result<P, (ErrorCode, String)> {
            serde_json::from_value(req.params)
                .map_err(|e| (ErrorCode::InvalidParams, e.to_string()))
        }
        let failed = |e: AnswerError| (ErrorCode::RequestFailed, e.to_string());
        let json = |v: serde_json::Result<serde_json::Value>| {
            v.map_err(|e| (ErrorCode::InternalError, e.to_string()))
        };
        match req.method.as_str() {
            request::HoverRequest::METHOD => {
                let p: HoverParams = params(req)?;
                let doc = p.text_document_position_params;
                let h = self
                    .ws
                    .hover(&doc.text_document.uri, doc.position)
                    .map_err(failed)?;
                json(serde_json::to_value(h))
            }
            request::GotoDefinition::METHOD => {
                let p: GotoDefinitionParams = params(req)?;
                let doc = p.text_document_position_params;
                let loc = self
                    .ws
                    .definition(&doc.text_document.uri, doc.position)
                    .map_err(failed)?;
                json(serde_json::to_value(
                    loc.map(GotoDefinitionResponse::Scalar),
                ))
            }
            request::Formatting::METHOD => {
                let p: DocumentFormattingParams = params(req)?;
                let edits = self.ws.format(&p.text_document.uri, None).map_err(failed)?;
                json(serde_json::to_value(edits))
            }
            request::CodeActionRequest::METHOD => {
                let p: CodeActionParams = params(req)?;
                json(serde_json::to_value(
                    self.translations(&p.text_document.uri),
                ))
            }
            request::ExecuteCommand::METHOD => {
                let p: ExecuteCommandParams = params(req)?;
                self.execute(p)?;
                Ok(serde_json::Value::Null)
            }
            other => Err((
                ErrorCode::MethodNotFound,
                format!("lm lsp does not answer {other}"),
            )),
        }
    }

    /// The code actions of a document: its keywords translated into each
    /// table it is not wholly in.
    fn translations(&self, uri: &Uri) -> Vec<CodeActionOrCommand> {
        let mut out = Vec::new();
        for (lang, title) in [
            (
                Lang::En,
                "Translate the keywords to English (lm fmt --lang en)",
            ),
            (
                Lang::Fr,
                "Translate the keywords to French (lm fmt --lang fr)",
            ),
        ] {
            let Ok(edits) = self.ws.format(uri, Some(lang)) else {
                continue;
            };
            if edits.is_empty() {
                continue;
            }
            out.push(CodeActionOrCommand::CodeAction(CodeAction {
                title: title.to_string(),
                kind: Some(CodeActionKind::new("source.translate")),
                edit: Some(WorkspaceEdit {
                    changes: Some(HashMap::from([(uri.clone(), edits)])),
                    ..WorkspaceEdit::default()
                }),
                command: Some(Command::new(
                    title.to_string(),
                    TRANSLATE.to_string(),
                    Some(vec![uri.as_str().into(), lang_word(lang).into()]),
                )),
                ..CodeAction::default()
            }));
        }
        out
    }

    /// `lm.translate [uri, "fr"|"en"]`: the edit is sent to the client
    /// (`workspace/applyEdit`), as the protocol has a server change files.
    fn execute(&mut self, p: ExecuteCommandParams) -> Result<(), (ErrorCode, String)> {
        let bad = |m: &str| (ErrorCode::InvalidParams, m.to_string());
        if p.command != TRANSLATE {
            return Err(bad(&format!(
                "unknown command {:?}; lm lsp has {TRANSLATE}",
                p.command
            )));
        }
        let uri: Uri = p
            .arguments
            .first()
            .and_then(|a| a.as_str())
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| bad("lm.translate takes [uri, \"fr\" | \"en\"]: no document URI"))?;
        let lang = match p.arguments.get(1).and_then(|a| a.as_str()) {
            Some("fr") => Lang::Fr,
            Some("en") => Lang::En,
            _ => {
                return Err(bad(
                    "lm.translate takes [uri, \"fr\" | \"en\"]: no language",
                ))
            }
        };
        let edits = self
            .ws
            .format(&uri, Some(lang))
            .map_err(|e| (ErrorCode::RequestFailed, e.to_string()))?;
        let edit = lsp_types::ApplyWorkspaceEditParams {
            label: Some(format!("lm fmt --lang {}", lang_word(lang))),
            edit: WorkspaceEdit {
                changes: Some(HashMap::from([(uri, edits)])),
                ..WorkspaceEdit::default()
            },
        };
        self.next_id += 1;
        let id = RequestId::from(format!("lm-{}", self.next_id));
        self.send(Message::Request(Request::new(
            id,
            request::ApplyWorkspaceEdit::METHOD.to_string(),
            edit,
        )));
        Ok(())
    }

    fn notification(&mut self, n: Notification) {
        let _ = catch_unwind(AssertUnwindSafe(|| self.notified(n)));
    }

    fn notified(&mut self, n: Notification) {
        match n.method.as_str() {
            notification::DidOpenTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidOpenTextDocumentParams>(n.params) {
                    let d = p.text_document;
                    self.mark(&d.uri);
                    self.ws.open(d.uri, d.text, d.version);
                }
            }
            notification::DidChangeTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidChangeTextDocumentParams>(n.params) {
                    // Full sync: the last change holds the whole text.
                    if let Some(c) = p.content_changes.into_iter().last() {
                        let d = p.text_document;
                        self.mark(&d.uri);
                        self.ws.change(d.uri, c.text, d.version);
                    }
                }
            }
            notification::DidCloseTextDocument::METHOD => {
                if let Ok(p) = serde_json::from_value::<DidCloseTextDocumentParams>(n.params) {
                    let uri = p.text_document.uri;
                    self.ws.close(&uri);
                    self.dirty.remove(uri.as_str());
                    // A closed file's diagnostics are cleared.
                    self.diagnostics(uri, Vec::new(), None);
                }
            }
            // didSave, cancelRequest, initialized, …: nothing to do.
            _ => {}
        }
    }

    /// A document changed: it and every open `.lm` document (one may
    /// include it) get new diagnostics.
    fn mark(&mut self, uri: &Uri) {
        for u in self.ws.lm_uris().into_iter().chain([uri.clone()]) {
            self.dirty.insert(u.as_str().to_string());
            self.uris.insert(u.as_str().to_string(), u);
        }
    }

    /// Diagnostics of every changed document.
    fn publish(&mut self) {
        if self.dirty.is_empty() {
            return;
        }
        let dirty = std::mem::take(&mut self.dirty);
        for key in dirty {
            let Some(uri) = self.uris.get(&key).cloned() else {
                continue;
            };
            let got = catch_unwind(AssertUnwindSafe(|| {
                let version = self.ws.doc(&uri).ok().map(|d| d.version);
                self.ws.diagnostics(&uri).ok().map(|d| (d, version))
            }));
            if let Ok(Some((diags, version))) = got {
                self.diagnostics(uri, diags, version);
            }
        }
    }

    fn diagnostics(&self, uri: Uri, diagnostics: Vec<lsp_types::Diagnostic>, version: Option<i32>) {
        let params = PublishDiagnosticsParams {
            uri,
            diagnostics,
            version,
        };
        self.send(Message::Notification(Notification::new(
            notification::PublishDiagnostics::METHOD.to_string(),
            params,
        )));
    }
}

fn lang_word(lang: Lang) -> &'static str {
    match lang {
        Lang::Fr => "fr",
        Lang::En => "en",
    }
}
