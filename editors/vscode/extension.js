// The pwac extension: highlighting comes from syntaxes/pwa.tmLanguage.json; this file starts
// `pwac lsp` (the binary of the setting `pwac.path`) for .pwa files.
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("pwac").get("path") || "pwac";
  const server = { command, args: ["lsp"] };
  client = new LanguageClient(
    "pwac",
    "pwac language server",
    { run: server, debug: server },
    { documentSelector: [{ scheme: "file", language: "pwa" }] }
  );
  context.subscriptions.push(client);
  client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
