#pragma once
// The viewer's session files (docs/viewer.md, "Session files"): a folder that the command line
// can read layer by layer, and one self-contained file for the autosave.
//
// Folder (Ctrl+Shift+S, --open DIR):
//   DIR/session.json  {"format": "garmentsketch-session", "version": 1, "active": 0,
//                      "design": "design.json", "layers": [...]}, innermost layer first; each layer
//                      {"name", "kind": "outline" | "profile", "visible", "material"?: {"preset",
//                      "color": [r, g, b] linear}}, an outline layer with "sketch": FILE, a profile
//                      layer with "arms_linked" (its strokes and mode are its garment, by name,
//                      in the design);
//   DIR/NN-NAME.json  one sketch file per outline layer (docs/sketch-format.md): `garmentsketch
//                      outline --sketch` builds that layer's garment;
//   DIR/design.json   the profile layers with strokes as one design file (docs/design-format.md),
//                      innermost first: `garmentsketch profile --design` builds them, layered.
// Inline (the autosave): the same session.json with each "sketch" and the "design" given as the
// files' JSON objects instead of file names. readSession reads both forms.
#include <string>

#include "session.h"

namespace gs::viewer {

// JSON text of a design that parseDesign reads back to the same design (floats round trip).
std::string formatDesign(const Design& design);

// Writes the folder form into `dir` (created if missing); files already there are replaced.
// Returns the session.json path. Throws InputError naming the file that could not be written.
std::string writeSessionFolder(const Session& session, const std::string& dir);
// The inline form's text.
std::string formatSessionInline(const Session& session);
// Reads either form (`path` a session.json, or a folder holding one). Throws InputError naming
// the file, the layer and the fault.
Document readSession(const std::string& path);
// True when `path` is a session file (its "format" is garmentsketch-session) or a folder holding
// one; false for anything else, without throwing.
bool isSessionFile(const std::string& path);

} // namespace gs::viewer
