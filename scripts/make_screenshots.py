#!/usr/bin/env python3
"""Remakes the viewer's screenshots in docs/ from the shipped examples.

Each frame is the viewer's own --replay screenshot (800 x 600, under Xvfb, the CPU path
regenerating): the example sketches' strokes are replayed as mouse drags, exactly as the tests
drive the viewer (docs/viewer-events.md). Run from anywhere after a build:

    python3 scripts/make_screenshots.py [--viewer build/viewer/garmentsketch-viewer] [--out docs]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def sketch_strokes(name):
    with open(os.path.join(ROOT, "examples", name + ".json")) as f:
        return json.load(f)["front"]["strokes"]


def design_strokes(name):
    with open(os.path.join(ROOT, "examples", "profile", name + ".json")) as f:
        return json.load(f)["garments"][0]["strokes"]


def drag(points, key, prefix=None, release=True):
    """A left-button drag through positions of `key` ("sketch" or "profile")."""
    events = []
    for i, p in enumerate(points):
        position = [prefix] + list(p) if prefix else list(p)
        events.append({"type": "press" if i == 0 else "move", key: position})
    if release:
        events.append({"type": "release", "button": "left"})
    return events


def outline_drags(strokes):
    return [e for stroke in strokes for e in drag(stroke, "sketch")]


def key(name, *mods):
    return {"type": "key", "key": name, "mods": list(mods)} if mods else {"type": "key", "key": name}


def orbit_turn():
    """Tab to orbit mode, a left drag across the view, one wheel step in."""
    return [key("tab"),
            {"type": "press", "button": "left", "x": 250, "y": 300},
            {"type": "move", "x": 330, "y": 290},
            {"type": "release", "button": "left", "x": 330, "y": 290},
            {"type": "scroll", "dy": 1}]


def park_cursor():
    """The cursor away from the panel, so that no tooltip shows."""
    return [{"type": "move", "x": 40, "y": 580}]


def frames():
    skirt = sketch_strokes("skirt")
    drawing = outline_drags(skirt[:2]) + drag(skirt[2][: len(skirt[2]) // 2], "sketch",
                                              release=False)
    tshirt = design_strokes("t_shirt")
    profile = [key("n", "shift"), key("m")]
    for stroke in tshirt["body"]:
        profile += drag(stroke, "profile", "body")
    for stroke in tshirt["arms"]:
        profile += drag(stroke, "profile", "arm")
    layers = (outline_drags(skirt) + [key("m"), key("m"), key("n")] +
              outline_drags(sketch_strokes("pullover")) + [key("m")] * 4 + orbit_turn())
    panel = outline_drags(skirt) + [
        {"type": "press", "button": "left", "panel": "##name"},
        {"type": "release", "button": "left", "panel": "##name"},
        key("a", "ctrl"), {"type": "text", "text": "Jupe plissée"}, key("enter"),
        key("m"), key("m")]
    return {
        "viewer-drawing.png": drawing,
        "viewer-outline.png": outline_drags(skirt),
        "viewer-orbit.png": outline_drags(skirt) + orbit_turn(),
        "viewer-profile.png": profile,
        "viewer-layers.png": layers,
        "viewer-panel.png": panel,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--viewer", default=os.path.join(ROOT, "build", "viewer",
                                                         "garmentsketch-viewer"))
    parser.add_argument("--out", default=os.path.join(ROOT, "docs"))
    args = parser.parse_args()
    if not os.access(args.viewer, os.X_OK):
        sys.exit(f"make_screenshots: no viewer at {args.viewer} (build it first)")
    with tempfile.TemporaryDirectory() as tmp:
        for name, events in frames().items():
            target = os.path.join(args.out, name)
            if name != "viewer-drawing.png":  # there the pen is down: a move would draw
                events = events + park_cursor()
            events = events + [{"type": "screenshot", "file": target}]
            replay = os.path.join(tmp, name + ".json")
            with open(replay, "w") as f:
                json.dump({"format": "garmentsketch-events", "version": 1, "events": events}, f)
            command = ["xvfb-run", "-a", "-s", "-screen 0 1024x768x24", args.viewer,
                       "--window", "800x600", "--cpu", "--replay", replay]
            result = subprocess.run(command, capture_output=True, text=True)
            if result.returncode != 0 or not os.path.exists(target):
                sys.stderr.write(result.stdout + result.stderr)
                sys.exit(f"make_screenshots: {name} failed (exit {result.returncode})")
            print(f"wrote {target}")


if __name__ == "__main__":
    main()
