#!/usr/bin/env python3
"""yaml_language_server.py: the scene schema works in the editors' YAML
language server, the real one (Red Hat's yaml-language-server, from npm).

The server runs headless over stdio, spoken to as an editor would speak
LSP: initialize, the yaml.schemas setting, then textDocument/didOpen of
each document, whose textDocument/publishDiagnostics are collected.

  - every example scene, opened as it is, gets no diagnostic: its
    modeline (# yaml-language-server: $schema=...) names the schema, and
    the schema accepts it;
  - the same example with a misspelt key added gets exactly one
    diagnostic, on that key's line: so the modeline does reach the schema;
  - a scene with a misspelt key (in camera, in a view of cameras, in an
    object, in a light, at the top), mapped to the schema by yaml.schemas
    alone, gets exactly one diagnostic, on that key's line.

Each claim is checked against every server of VERSIONS that is installed.
Documents are opened with their text, so the misspelt ones need no file;
a document's URI only says where its modeline's relative path starts.
Where node or yaml-language-server is missing (scripts/setup installs it
with npm) the test skips with exit status 77, saying why. Runs from
anywhere: the project root is two folders above this file.
"""
import glob
import json
import os
import pathlib
import select
import shutil
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "dsl" / "sdgc-scene.schema.json"
# Not a timing: only how long to wait for an answer before calling the
# server hung, far above the second or so it takes.
PATIENCE_S = 120


# The versions scripts/setup installs: the current release, and the last
# that implements draft 7 only, as the server many editors still bundle
# does (1.20 and later read 2019-09 and 2020-12 as well). The schema must
# work in both.
VERSIONS = ("1.25.0", "1.19.2")


def servers():
    """(name, command) for each server found; YAML_LANGUAGE_SERVER, a path
    to a server's bin/yaml-language-server, names one instead."""
    node = shutil.which("node") or shutil.which("nodejs")
    if not node:
        return []
    if os.environ.get("YAML_LANGUAGE_SERVER"):
        return [(os.environ["YAML_LANGUAGE_SERVER"], [node, os.environ["YAML_LANGUAGE_SERVER"], "--stdio"])]
    cache = os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache")
    found = []
    for version in VERSIONS:
        path = os.path.join(cache, "sdgc", "npm", "yaml-language-server-" + version, "node_modules",
                            "yaml-language-server", "bin", "yaml-language-server")
        if os.path.isfile(path):
            found.append(("yaml-language-server " + version, [node, path, "--stdio"]))
    return found


class Server:
    """One yaml-language-server process and the LSP framing around it."""

    def __init__(self, command, settings):
        self.settings = settings
        self.proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL)
        self.buffer = b""
        self.next_id = 1
        self.diagnostics = {}

    def send(self, message):
        body = json.dumps(dict(message, jsonrpc="2.0")).encode()
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
        self.proc.stdin.flush()

    def request(self, method, params):
        ident = self.next_id
        self.next_id += 1
        self.send({"id": ident, "method": method, "params": params})
        return self.wait(lambda m: m.get("id") == ident and "method" not in m)

    def notify(self, method, params):
        self.send({"method": method, "params": params})

    def read_message(self):
        while True:
            head, sep, rest = self.buffer.partition(b"\r\n\r\n")
            if sep:
                length = next(int(line.split(b":")[1]) for line in head.split(b"\r\n")
                              if line.lower().startswith(b"content-length:"))
                if len(rest) >= length:
                    self.buffer = rest[length:]
                    return json.loads(rest[:length])
            ready, _, _ = select.select([self.proc.stdout], [], [], PATIENCE_S)
            chunk = os.read(self.proc.stdout.fileno(), 65536) if ready else b""
            if not chunk:
                raise SystemExit("yaml-language-server sent nothing for %d s, or exited" % PATIENCE_S)
            self.buffer += chunk

    def wait(self, done):
        """Reads messages, answering the server's requests and keeping its
        diagnostics, until one satisfies `done`."""
        while True:
            message = self.read_message()
            if message.get("method") == "textDocument/publishDiagnostics":
                params = message["params"]
                self.diagnostics[params["uri"]] = params["diagnostics"]
            elif message.get("method") == "workspace/configuration":
                # The server asks for its settings, section by section, as
                # well as being told them: answer as an editor does.
                items = message["params"]["items"]
                self.send({"id": message["id"],
                           "result": [self.settings.get(item.get("section")) for item in items]})
            elif "method" in message and "id" in message:
                # client/registerCapability and the like: nothing to add.
                self.send({"id": message["id"], "result": None})
            if done(message):
                return message

    def diagnose(self, uri, text):
        """Opens a document and returns the diagnostics the server gives it."""
        self.diagnostics.pop(uri, None)
        self.notify("textDocument/didOpen",
                    {"textDocument": {"uri": uri, "languageId": "yaml", "version": 1, "text": text}})
        self.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics"
                  and m["params"]["uri"] == uri)
        return self.diagnostics[uri]

    def close(self):
        self.request("shutdown", None)
        self.notify("exit", None)
        self.proc.wait(timeout=PATIENCE_S)


def start(command, mapped_glob):
    settings = {"yaml": {
        "validate": True,
        "schemas": {SCHEMA.as_uri(): [mapped_glob]},
        # No catalogue from the network: only the schema under test applies.
        "schemaStore": {"enable": False},
    }}
    server = Server(command, settings)
    server.request("initialize", {"processId": os.getpid(), "rootUri": ROOT.as_uri(), "capabilities": {}})
    server.notify("initialized", {})
    server.notify("workspace/didChangeConfiguration", {"settings": settings})
    return server


def describe(diagnostics):
    return "; ".join("line %d: %s" % (d["range"]["start"]["line"] + 1, d["message"]) for d in diagnostics)


def expect_one_at(failures, what, diagnostics, line, key):
    """Exactly one diagnostic, on `line` (1-based), naming `key`."""
    if (len(diagnostics) != 1 or diagnostics[0]["range"]["start"]["line"] + 1 != line
            or key not in diagnostics[0]["message"]):
        failures.append("%s: expected one diagnostic naming '%s' at line %d, got %d: %s"
                        % (what, key, line, len(diagnostics), describe(diagnostics)))


# Scenes mapped to the schema by yaml.schemas alone, each with one
# misspelt key; the line of the key is found by its text.
MISSPELT = {
    "camera": ("postion", "classes: {background: 0, unlabeled: 255}\n"
                          "camera:\n  fov_y: 50\n  postion: [0, 1, 3]\n  look_at: [0, 0, 0]\n"),
    "a view of cameras": ("folow", "classes: {background: 0, unlabeled: 255}\n"
                                   "cameras:\n  - {name: left, position: [0, 1, 3], look_at: [0, 0, 0]}\n"
                                   "  - name: right\n    folow: left\n"),
    "an object": ("materal", "classes: {background: 0, unlabeled: 255}\n"
                             "assets: {crate: {box: [1, 1, 1]}}\n"
                             "objects:\n  - name: crate\n    asset: crate\n    materal: grey\n"
                             "camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"),
    "a light": ("temprature", "classes: {background: 0, unlabeled: 255}\n"
                              "lights:\n  - sphere: {position: [0, 3, 0], radius: 0.1, power: 10}\n"
                              "  - sphere:\n      position: [1, 3, 0]\n      radius: 0.1\n      power: 10\n"
                              "      temprature: 3000\n"
                        "camera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"),
    "the top level": ("ligths", "classes: {background: 0, unlabeled: 255}\n"
                                "ligths: []\ncamera: {position: [0, 1, 3], look_at: [0, 0, 0]}\n"),
}


def line_of(text, key):
    return next(i + 1 for i, line in enumerate(text.splitlines()) if line.lstrip(" -{").startswith(key + ":"))


def check(command, failures):
    """The claims of this file's opening, against one server."""
    mapped = "/sdgc-yaml-language-server-test/*.yaml"
    server = start(command, mapped)
    examples = sorted(glob.glob(str(ROOT / "examples" / "*" / "scene.yaml")))
    assert examples, "no examples found under " + str(ROOT)
    for path in examples:
        text = pathlib.Path(path).read_text()
        name = os.path.relpath(path, ROOT)
        got = server.diagnose(pathlib.Path(path).as_uri(), text)
        if got:
            failures.append("%s: expected no diagnostic, got %d: %s" % (name, len(got), describe(got)))
        if not text.startswith("# yaml-language-server: $schema="):
            failures.append("%s: no modeline on its first line" % name)
        misspelt = text + "\nrendr: {subframes: 1}\n"
        uri = (pathlib.Path(path).parent / "misspelt.yaml").as_uri()
        expect_one_at(failures, name + " with 'rendr' added", server.diagnose(uri, misspelt),
                      line_of(misspelt, "rendr"), "rendr")
    for what, (key, text) in MISSPELT.items():
        uri = "file://" + mapped.replace("*", key)
        expect_one_at(failures, "'%s' in %s" % (key, what), server.diagnose(uri, text), line_of(text, key), key)
    server.close()
    return len(examples)


def main():
    found = servers()
    if not found:
        print("node or yaml-language-server is not installed (scripts/setup installs it with npm): skipping")
        return 77
    failed = False
    for name, command in found:
        failures = []
        count = check(command, failures)
        for failure in failures:
            print("FAIL: %s: %s" % (name, failure))
        if not failures:
            print("%s: %d examples give no diagnostic; each misspelt key gives one, on its line" % (name, count))
        failed = failed or bool(failures)
    missing = [v for v in VERSIONS if not any(v in name for name, _ in found)]
    if missing and not os.environ.get("YAML_LANGUAGE_SERVER"):
        print("not installed, so not checked: yaml-language-server " + ", ".join(missing))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
