// The LM extension: starts `lm lsp` (the language server of .lm, .lmg and
// .lmt files) over standard input and output, and offers the French and
// English translation of the keywords (the server's `lm.translate`).
'use strict';

const vscode = require('vscode');
const { LanguageClient, TransportKind } = require('vscode-languageclient/node');

let client;

function activate(context) {
  const config = vscode.workspace.getConfiguration('lm');
  const command = config.get('server.path') || 'lm';
  const cell = config.get('cell');
  // `lm lsp --stdio`: the client adds `--stdio` for this transport.
  const run = { command, args: ['lsp'], transport: TransportKind.stdio };
  client = new LanguageClient(
    'lm',
    'LM language server',
    { run, debug: run },
    {
      documentSelector: [
        { scheme: 'file', language: 'lm' },
        { scheme: 'file', language: 'lm-geo' },
        { scheme: 'file', language: 'lmtraj' },
      ],
      initializationOptions: cell ? { cell } : {},
    },
  );
  const translate = (lang) => () => {
    const editor = vscode.window.activeTextEditor;
    if (!editor) {
      return;
    }
    return client.sendRequest('workspace/executeCommand', {
      command: 'lm.translate',
      arguments: [editor.document.uri.toString(), lang],
    });
  };
  context.subscriptions.push(
    vscode.commands.registerCommand('lm.translateToEnglish', translate('en')),
    vscode.commands.registerCommand('lm.translateToFrench', translate('fr')),
  );
  client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
